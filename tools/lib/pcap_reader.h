// Host input from files: pcap / pcapng captures and raw payload files (recording.bin), read with
// the core parser (lxguard/ingest/capture.h) over a memory-mapped file, plus the Ethernet/IP/UDP step
// (lxguard/ingest/net.h) that turns captured frames into lidar datagrams. Errors name the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "lxguard/ingest/capture.h"
#include "lxguard/ingest/net.h"

namespace lxg::tools {

class CaptureFile {
 public:
  CaptureFile() = default;
  CaptureFile(const CaptureFile&) = delete;
  CaptureFile& operator=(const CaptureFile&) = delete;
  ~CaptureFile();

  // Opens a pcap or pcapng file; with raw_record_bytes > 0, a raw file of payloads of that size.
  // On failure returns false and sets *error to "PATH: reason".
  bool open(const std::string& path, std::string* error, std::size_t raw_record_bytes = 0);

  // The next lidar datagram (data or position port, from the configured source). Frames that
  // net drops are counted in net_counters() and skipped. Returns false at the end of the file;
  // end_error() then says why if the file ended badly (a truncated record), else is empty.
  // For raw files every record is a data-port payload (no Ethernet layer to check).
  bool next_datagram(const NetConfig& config, UdpDatagram* out, std::uint64_t* timestamp_ns = nullptr);

  const CaptureReader& reader() const { return reader_; }
  const NetCounters& net_counters() const { return net_; }
  const std::string& end_error() const { return end_error_; }
  const std::string& path() const { return path_; }
  std::size_t size_bytes() const { return size_; }
  // After the whole file was read: "PATH: no data from the configured lidar ..." when no data
  // datagram passed the source filter but some came from other sources (a filter mismatch must
  // never pass for an empty, quiet scene), else "".
  std::string wrong_source_error() const;

 private:
  void close();
  std::string path_;
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
  bool mapped_ = false;
  CaptureReader reader_;
  NetCounters net_;
  std::string end_error_;
};

}  // namespace lxg::tools
