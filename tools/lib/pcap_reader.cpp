#include "tools/lib/pcap_reader.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace lxg::tools {

CaptureFile::~CaptureFile() { close(); }

std::string CaptureFile::wrong_source_error() const {
  if (net_.data_datagrams != 0 || net_.dropped[NetDrop::kWrongSource] == 0) return "";
  return path_ + ": no data from the configured lidar (lidar.source_ip); " +
         std::to_string(net_.dropped[NetDrop::kWrongSource]) +
         " datagrams came from other sources (set lidar.source_ip, or 0.0.0.0 for any)";
}

void CaptureFile::close() {
  if (mapped_ && data_) munmap(const_cast<std::uint8_t*>(data_), size_);
  data_ = nullptr;
  size_ = 0;
  mapped_ = false;
}

bool CaptureFile::open(const std::string& path, std::string* error, std::size_t raw_record_bytes) {
  close();
  path_ = path;
  end_error_.clear();
  net_ = NetCounters{};
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) {
    *error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    *error = path + ": not a regular file";
    ::close(fd);
    return false;
  }
  size_ = static_cast<std::size_t>(st.st_size);
  static const std::uint8_t kEmpty[1] = {0};
  if (size_ == 0) {
    data_ = kEmpty;
  } else {
    void* m = mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (m == MAP_FAILED) {
      *error = path + ": cannot map: " + std::strerror(errno);
      ::close(fd);
      size_ = 0;
      return false;
    }
    data_ = static_cast<const std::uint8_t*>(m);
    mapped_ = true;
  }
  ::close(fd);
  const ByteSpan bytes(data_, size_);
  const Status s = raw_record_bytes ? reader_.open_raw(bytes, raw_record_bytes) : reader_.open(bytes);
  if (!s) {
    *error = path + ": " + s.reason();
    return false;
  }
  return true;
}

bool CaptureFile::next_datagram(const NetConfig& config, UdpDatagram* out, std::uint64_t* timestamp_ns) {
  CaptureRecord rec;
  for (;;) {
    const Status s = reader_.next(&rec);
    if (!s) {
      if (s.code() != StatusCode::kNotFound) end_error_ = path_ + ": " + s.reason();
      return false;
    }
    if (timestamp_ns) *timestamp_ns = rec.timestamp_ns;
    if (reader_.format() == CaptureFormat::kRawPayloads) {
      ++net_.frames;
      ++net_.data_datagrams;
      *out = UdpDatagram{};
      out->kind = PayloadKind::kData;
      out->payload = rec.data;
      out->destination_port = config.data_port;
      return true;
    }
    if (parse_frame(rec.data, config, &net_, out)) return true;
  }
}

}  // namespace lxg::tools
