#include "tools/lib/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <ctime>

#include "tools/lib/sim/pcap_writer.h"

namespace lxg::sim {

namespace {

constexpr std::uint64_t kEpochBaseUs = 1717236000ULL * 1000000ULL;  // 2024-06-01 10:00:00 UTC
constexpr double kLatencyUs = 20.0;
constexpr double kEdgeOffsetDeg = 0.09;  // half the beam divergence: where dual returns come from
constexpr double kEdgeMinSeparationM = 1.0;
constexpr double kEdgeStrengthScale = 0.35;

// One laser pulse's candidate echoes (main, weather, beam edge), at most three.
struct Candidates {
  Echo e[3];
  int n = 0;
  void add(const Echo& x) { e[n++] = x; }
  int strongest(int skip = -1) const {
    int best = -1;
    for (int i = 0; i < n; ++i)
      if (i != skip && (best < 0 || e[i].strength > e[best].strength)) best = i;
    return best;
  }
  int last() const {
    int best = -1;
    for (int i = 0; i < n; ++i)
      if (best < 0 || e[i].range_m > e[best].range_m) best = i;
    return best;
  }
};

struct Posed {
  std::size_t target;
  std::size_t first, count;  // range in the packet's posed primitives
};

}  // namespace

std::optional<std::string> validate(const SimOptions& o) {
  if (!(o.rpm >= 300 && o.rpm <= 1200)) return "--rpm: expected 300..1200";
  if (o.frames < 1) return "--frames: expected at least 1";
  if (o.min_points < 1) return "--min-points: expected at least 1";
  // As config.h: [start, end) with end up to 36000; start == end is ambiguous.
  if (o.fov.start < 0 || o.fov.start > 35999 || o.fov.end < 0 || o.fov.end > 36000 ||
      o.fov.start == o.fov.end)
    return "--fov: expected START in 0..35999 and END in 0..36000 cdeg, START != END";
  if (!o.cr.valid()) return "--cr: expected xmin<xmax, ymin<ymax, zmin<zmax";
  if (!(std::fabs(o.misaim_deg) <= 10)) return "--misaim-deg: expected -10..10";
  if (!(o.clear_s >= 0)) return "--clear-s: expected >= 0";
  if (o.start_us >= kMicrosPerHour) return "--start-us: expected < 3600000000";
  return std::nullopt;
}

double capture_duration_us(const SimOptions& o) {
  const double rot_us = 60e6 / o.rpm;
  const double pkt = packet_period_us(o.dual);
  const double n_pkt = std::floor(o.frames * rot_us / pkt) + 1;
  return n_pkt * pkt;
}

Mat3 misaim_rotation(double d) {
  if (d == 0) return Mat3{};
  return Mat3::rotation_deg(-d, d / 2, d / 4);
}

namespace {

// Round half away from zero, without the libm call (hot path).
inline std::int32_t round_i32(double v) { return static_cast<std::int32_t>(v + (v >= 0 ? 0.5 : -0.5)); }

// sin/cos of every azimuth in cdeg, for decoding points exactly as the pipeline will.
struct AzTable {
  std::vector<double> s, c;
  AzTable() : s(36000), c(36000) {
    for (int i = 0; i < 36000; ++i) {
      s[i] = std::sin(i * 0.01 * kDegToRad);
      c[i] = std::cos(i * 0.01 * kDegToRad);
    }
  }
};
const AzTable& az_table() {
  static const AzTable t;
  return t;
}

// The elevation band of each laser's rays in the scene frame: its elevation, widened by the
// mis-aim (a rotation by D degrees tilts no ray by more than about 1.2 D).
std::vector<std::pair<double, double>> laser_bands(double misaim_deg) {
  std::vector<std::pair<double, double>> b;
  const double margin = (1.25 * std::fabs(misaim_deg) + 0.01) * kDegToRad;
  for (int e : kLaserElevationDeg) b.push_back({e * kDegToRad - margin, e * kDegToRad + margin});
  return b;
}

// One capture in progress: the state of simulate(), split into the steps of a packet.
class Run {
 public:
  Run(const World& world, const SimOptions& o, std::ostream* pcap_out, std::ostream* labels_out)
      : w_(world),
        o_(o),
        dual_(o.dual),
        pkt_us_(packet_period_us(o.dual)),
        az_blocks_(sequences_per_packet(o.dual) / 2),
        rate_(o.rpm * 6e-6),
        az0_(o.fov.end / 100.0),
        span_cdeg_(o.fov.span()),
        rot_(misaim_rotation(o.misaim_deg)),
        rotated_(!rot_.is_identity()),
        rot_t_(rot_.transposed()),
        tilt_deg_(world.effects.vibration.max_tilt_deg(capture_duration_us(o) * 1e-6)),
        cull_margin_deg_(2 * (std::fabs(o.misaim_deg) + tilt_deg_) + 1.0),
        cr_m_(o.cr.metres()),
        weather_(o.weather ? weather_preset(*o.weather) : world.weather),
        key_salt_(mix64(o.seed ^ 0x6c78677561726421ULL)),
        caster_(world.site, laser_bands(std::fabs(o.misaim_deg) + tilt_deg_)),
        sensor_rng_(o.seed, Stream::kSensor),
        weather_rng_(o.seed, Stream::kWeather),
        book_(o.cr, o.min_points, &world.targets, rot_t_, labels_out),
        az_(az_table()),
        mixed_(world.effects.mixed),
        effects_rng_(o.seed, static_cast<Stream>(7)),
        vibration_(world.effects.vibration, o.seed, capture_duration_us(o) * 1e-6, o.frames + 1),
        clumps_(world.effects.clumps, o.seed, capture_duration_us(o) * 1e-6),
        rot_now_(rot_) {
    if (pcap_out) pcap_.emplace(pcap_out);
    for (int l = 0; l < 16; ++l) {
      cos_el_[l] = std::cos(kLaserElevationDeg[l] * kDegToRad);
      sin_el_[l] = std::sin(kLaserElevationDeg[l] * kDegToRad);
    }
    const double step = rate_ * kFiringUs * kDegToRad, edge = kEdgeOffsetDeg * kDegToRad;
    cos_step_ = std::cos(step);
    sin_step_ = std::sin(step);
    cos_edge_ = std::cos(edge);
    sin_edge_ = std::sin(edge);
    next_gps_us_ = (std::uint64_t{o.start_us} + 999999) / 1000000 * 1000000;
    cos_foot_ = std::cos(mixed_.footprint_deg * kDegToRad);
    sin_foot_ = std::sin(mixed_.footprint_deg * kDegToRad);
  }

  SimStats run() {
    const auto packets = static_cast<std::uint64_t>(std::llround(capture_duration_us(o_) / pkt_us_));
    for (std::uint64_t p = 0; p < packets; ++p) packet(p);
    book_.finish();
    st_.packets = packets;
    st_.frames = book_.frames_written();
    st_.labelled_targets = book_.labelled_targets();
    st_.pcap_bytes = pcap_ ? pcap_->bytes() : 0;
    st_.capture_s = static_cast<double>(packets) * pkt_us_ * 1e-6;
    return st_;
  }

 private:
  void packet(std::uint64_t p) {
    const double t0 = static_cast<double>(p) * pkt_us_;
    const double t_mid_s = (t0 + 0.5 * pkt_us_) * 1e-6;
    caster_.set_time(t_mid_s);
    if (vibration_.enabled()) shake(t0, t_mid_s);
    pose_targets(t0, t_mid_s);

    // Block azimuths as cdeg turned since the start (u), written mod 36000.
    std::int64_t u[kBlocksPerPacket];
    for (int j = 0; j < az_blocks_; ++j) u[j] = std::llround(rate_ * (t0 + j * kBlockUs) * 100.0);
    ts_ = static_cast<std::uint32_t>((std::uint64_t{o_.start_us} + static_cast<std::uint64_t>(t0)) %
                                     kMicrosPerHour);
    hit_targets_.clear();
    last_window_ = -1;
    for (int j = 0; j < az_blocks_; ++j) {
      // The last block interpolates with the previous block's step, as a decoder must.
      const std::int64_t step = j + 1 < az_blocks_ ? u[j + 1] - u[j] : u[j] - u[j - 1];
      const auto az_block = static_cast<std::uint16_t>((o_.fov.end + u[j]) % 36000);
      blocks_[dual_ ? 2 * j : j].azimuth_cdeg = az_block;
      blocks_[dual_ ? 2 * j + 1 : j].azimuth_cdeg = az_block;
      for (int half = 0; half < 2; ++half) sequence(p, t0, j, half, u[j], step);
    }
    for (const auto& b : blocks_)
      for (const auto& c : b.ch) st_.returns += c.distance_2mm != 0;
    record_geometry();
    if (pcap_) write_packet(t0);
  }

  // Poses the targets this packet's azimuth range can see and hands them to the caster.
  void pose_targets(double t0, double t_mid_s) {
    caster_.clear_dynamic();
    posed_.clear();
    posed_targets_.clear();
    const double lo = az0_ + rate_ * t0 - cull_margin_deg_;
    const double width = rate_ * pkt_us_ + 2 * cull_margin_deg_;
    for (std::size_t i = 0; i < w_.targets.size(); ++i) {
      const Target& tg = w_.targets[i];
      Pose pose;
      if (!tg.pose_at(t_mid_s, &pose)) continue;
      const double d = std::hypot(pose.x, pose.y), rb = tg.bound_radius();
      if (d > rb) {
        const double half = std::asin(rb / d) / kDegToRad;
        double rel = std::fmod(azimuth_deg(pose.x, pose.y) - half - lo, 360.0);
        if (rel < 0) rel += 360.0;
        if (rel > width && rel < 360.0 - 2 * half) continue;
      }
      const std::size_t first = posed_.size();
      tg.emit(t_mid_s, pose, w_.site.support_z(pose.x, pose.y), &posed_);
      posed_targets_.push_back({i, first, posed_.size() - first});
      for (std::size_t k = first; k < posed_.size(); ++k) caster_.add_dynamic(posed_[k]);
    }
    if (clumps_.enabled()) {
      clump_prims_.clear();
      clumps_.alive(t_mid_s, &clump_prims_);
      for (const Prim& c : clump_prims_) caster_.add_dynamic(c);
    }
  }

  // The mast's motion this packet (effects.h): the mis-aim plus the vibration's pitch and roll
  // of the sweep the packet belongs to. (Labels keep the nominal pose: a few cm at 10 m.)
  void shake(double t0, double t_mid_s) {
    const int sweep = static_cast<int>(rate_ * t0 / 360.0);
    double pitch = 0, roll = 0;
    vibration_.at(t_mid_s, sweep, &pitch, &roll);
    const double d = o_.misaim_deg;
    rot_now_ = Mat3::rotation_deg(-d + pitch, d / 2 + roll, d / 4);
  }

  // Mixed pixel (effects.h): the beam's other edge, footprint_deg further along the rotation;
  // when it meets a surface more than min_jump_m away from the main hit, the sensor reports,
  // with probability `prob`, one range in between (a point on neither surface: owner static).
  void mix_edge(double sin_a, double cos_a, double az_deg, int l, std::uint64_t key, const Hit& hit, Echo* e) {
    Hit other;
    double az_o = az_deg + mixed_.footprint_deg;
    if (az_o >= 360.0) az_o -= 360.0;
    if (!cast(sin_a * cos_foot_ + cos_a * sin_foot_, cos_a * cos_foot_ - sin_a * sin_foot_, az_o, l,
              key ^ 0x4000000000000000ULL, &other))
      return;
    if (std::fabs(other.t - hit.t) <= mixed_.min_jump_m || !effects_rng_.chance(mixed_.prob)) return;
    e->range_m += effects_rng_.uniform(0.15, 0.85) * (other.t - hit.t);
    e->strength *= 0.5;
    e->owner = kOwnerStatic;
  }

  // Casts a ray at sensor azimuth (sin_a, cos_a), az_deg in [0, 360), for laser l.
  bool cast(double sin_a, double cos_a, double az_deg, int l, std::uint64_t key, Hit* hit) const {
    Vec3 d{cos_el_[l] * sin_a, cos_el_[l] * cos_a, sin_el_[l]};
    double el = kLaserElevationDeg[l] * kDegToRad;
    if (rotated_ || vibration_.enabled()) {
      d = rot_now_ * d;
      az_deg = azimuth_deg(d.x, d.y);
      el = std::asin(std::clamp(d.z, -1.0, 1.0));
    }
    return caster_.cast(Ray{{0, 0, 0}, d}, az_deg, el, key, o_.sensor.max_range_m + 1.0, hit, l);
  }

  // One firing sequence (16 lasers) of az-block j: cast, model, write, label.
  void sequence(std::uint64_t p, double t0, int j, int half, std::int64_t u_block, std::int64_t step) {
    const double t_seq = t0 + j * kBlockUs + half * kSequenceUs;
    const double az_seq = az0_ + rate_ * t_seq;
    double az_mod = std::fmod(az_seq, 360.0);
    double sa = std::sin(az_seq * kDegToRad), ca = std::cos(az_seq * kDegToRad);
    const double az_step = rate_ * kFiringUs;
    DataBlock& even = blocks_[dual_ ? 2 * j : j];
    DataBlock& odd = blocks_[dual_ ? 2 * j + 1 : j];
    for (int l = 0; l < 16; ++l) {
      if (l > 0) {  // the next laser fires 2.304 us later: turn by the rotation in that time
        const double s2 = sa * cos_step_ + ca * sin_step_;
        ca = ca * cos_step_ - sa * sin_step_;
        sa = s2;
        az_mod += az_step;
        if (az_mod >= 360.0) az_mod -= 360.0;
      }
      const double t = t_seq + l * kFiringUs;
      const std::uint64_t key = key_salt_ ^ (p * 512 + static_cast<std::uint64_t>(j * 32 + half * 16 + l));
      ++st_.firings;
      Candidates cand;
      Hit hit;
      const bool found = cast(sa, ca, az_mod, l, key, &hit);
      Echo e;
      if (found && make_echo(hit, o_.sensor, weather_, sensor_rng_, &e)) {
        if (mixed_.prob > 0) mix_edge(sa, ca, az_mod, l, key, hit, &e);
        cand.add(e);
      }
      if (weather_echo(weather_, found ? hit.t : 1e9, weather_rng_, &e)) {
        cand.add(e);
        ++st_.weather_returns;
      }
      if (dual_) {
        Hit edge;
        double az_e = az_mod + kEdgeOffsetDeg;
        if (az_e >= 360.0) az_e -= 360.0;
        if (cast(sa * cos_edge_ + ca * sin_edge_, ca * cos_edge_ - sa * sin_edge_, az_e, l,
                 key ^ 0x8000000000000000ULL, &edge) &&
            make_echo(edge, o_.sensor, weather_, sensor_rng_, &e) &&
            (!found || std::fabs(e.range_m - hit.t) > kEdgeMinSeparationM)) {
          e.strength *= kEdgeStrengthScale;
          cand.add(e);
        }
      }
      // Strongest; or last + strongest (the second strongest when the last is also the
      // strongest; the one echo twice when there is only one).
      int pick_a = -1, pick_b = -1;
      if (!dual_) {
        pick_a = cand.strongest();
      } else if (cand.n > 0) {
        pick_a = cand.last();
        pick_b = cand.strongest();
        if (pick_b == pick_a) {
          const int second = cand.strongest(pick_a);
          if (second >= 0) pick_b = second;
        }
      }
      const int ch = half * 16 + l;
      even.ch[ch] = record(cand, pick_a);
      if (dual_) odd.ch[ch] = record(cand, pick_b);

      // The firing as the pipeline decodes it: its window, and the points.
      const std::int64_t off_ns = half * 55296 + l * 2304;
      const std::int64_t turned = u_block + step * off_ns / 110592;  // cdeg since the start
      const std::int64_t q = turned - (36000 - span_cdeg_);
      if (q < 0 || q % 36000 >= span_cdeg_ || q / 36000 >= o_.frames) continue;
      const int w = static_cast<int>(q / 36000);
      if (w != last_window_) {
        book_.touch(w, ts_);
        last_window_ = w;
      }
      const auto az_dec = static_cast<std::size_t>((o_.fov.end + turned) % 36000);
      for (int k = 0; k < (dual_ ? 2 : 1); ++k) {
        const ChannelRecord rec = k ? odd.ch[ch] : even.ch[ch];
        if (rec.distance_2mm == 0) continue;
        // Identical records in the two blocks are one point, as the decoder counts them.
        if (k == 1 && rec.distance_2mm == even.ch[ch].distance_2mm &&
            rec.reflectivity == even.ch[ch].reflectivity)
          continue;
        label_point(w, cand.e[k ? pick_b : pick_a].owner, rec.distance_2mm, l, az_dec, t);
      }
    }
  }

  static ChannelRecord record(const Candidates& cand, int pick) {
    ChannelRecord r;
    if (pick >= 0) {
      r.distance_2mm = distance_units(cand.e[pick].range_m);
      r.reflectivity = cand.e[pick].reflectivity;
    }
    return r;
  }

  void label_point(int w, std::int32_t owner, std::uint16_t units, int l, std::size_t az_cdeg, double t_us) {
    const double r = units * 2.0, horiz = r * cos_el_[l];
    const std::int32_t x = round_i32(horiz * az_.s[az_cdeg]);
    const std::int32_t y = round_i32(horiz * az_.c[az_cdeg]);
    const std::int32_t z = round_i32(r * sin_el_[l]);
    if (!o_.cr.contains(x, y, z)) return;
    book_.point(w, owner, x, y, z, t_us * 1e-6);
    if (owner <= 0) return;
    for (std::size_t s = 0; s < posed_targets_.size(); ++s)
      if (w_.targets[posed_targets_[s].target].id == owner &&
          std::find(hit_targets_.begin(), hit_targets_.end(), std::pair{s, w}) == hit_targets_.end())
        hit_targets_.push_back({s, w});
  }

  // The true geometry of every target counted in this packet, sensor frame, clipped to the CR.
  void record_geometry() {
    for (const auto& [s, w] : hit_targets_) {
      const Posed& pt = posed_targets_[s];
      Aabb box;
      for (std::size_t k = pt.first; k < pt.first + pt.count; ++k) {
        const Aabb b = rotated_ ? posed_[k].bounds().rotated(rot_t_) : posed_[k].bounds();
        box.add(b.intersected(cr_m_));
      }
      book_.geometry(w, w_.targets[pt.target].id, box);
    }
  }

  void write_packet(double t0) {
    encode_data_packet(blocks_, ts_, dual_ ? kModeDual : kModeStrongest, kProductVlp16, payload_);
    const std::uint64_t lidar_us = std::uint64_t{o_.start_us} + static_cast<std::uint64_t>(t0);
    const std::uint64_t data_epoch = kEpochBaseUs + std::uint64_t{o_.start_us} +
                                     static_cast<std::uint64_t>(std::llround(t0 + pkt_us_ + kLatencyUs));
    bool data_written = false;
    while (o_.gps && next_gps_us_ < lidar_us + static_cast<std::uint64_t>(pkt_us_)) {
      const std::uint64_t gps_epoch = kEpochBaseUs + next_gps_us_ + 50;
      if (!data_written && data_epoch < gps_epoch) {
        pcap_->write(data_epoch, udp_frame(kLidarData, kBroadcastData, payload_, kVlp16PacketBytes));
        data_written = true;
      }
      const auto secs = static_cast<std::time_t>((kEpochBaseUs + next_gps_us_) / 1000000);
      std::tm utc{};
      gmtime_r(&secs, &utc);
      encode_position_packet(static_cast<std::uint32_t>(next_gps_us_ % kMicrosPerHour),
                             gprmc_sentence(utc.tm_hour, utc.tm_min, utc.tm_sec, utc.tm_mday,
                                            utc.tm_mon + 1, utc.tm_year + 1900),
                             position_);
      pcap_->write(gps_epoch, udp_frame(kLidarPosition, kBroadcastPosition, position_, kVlp16PositionBytes));
      ++st_.position_packets;
      next_gps_us_ += 1000000;
    }
    if (!data_written) pcap_->write(data_epoch, udp_frame(kLidarData, kBroadcastData, payload_, kVlp16PacketBytes));
  }

  const World& w_;
  const SimOptions& o_;
  const bool dual_;
  const double pkt_us_;
  const int az_blocks_;
  const double rate_;  // deg per us
  const double az0_;
  const std::int64_t span_cdeg_;
  const Mat3 rot_;
  const bool rotated_;
  const Mat3 rot_t_;
  const double tilt_deg_;  // the vibration's largest tilt (0: none)
  const double cull_margin_deg_;
  const Aabb cr_m_;
  const Weather weather_;
  const std::uint64_t key_salt_;
  Caster caster_;
  Rng sensor_rng_, weather_rng_;
  std::optional<PcapWriter> pcap_;
  LabelBook book_;
  const AzTable& az_;
  double cos_el_[16], sin_el_[16];
  double cos_step_, sin_step_, cos_edge_, sin_edge_;
  std::uint64_t next_gps_us_;
  SimStats st_;

  const MixedPixels mixed_;
  Rng effects_rng_;  // the mixed pixels' draws (effects.cpp numbers the other effects' streams)
  const VibrationPath vibration_;
  const ClumpField clumps_;
  Mat3 rot_now_;
  double cos_foot_ = 1, sin_foot_ = 0;
  std::vector<Prim> clump_prims_;
  std::vector<Prim> posed_;
  std::vector<Posed> posed_targets_;
  std::vector<std::pair<std::size_t, int>> hit_targets_;  // (posed slot, window) this packet
  std::array<DataBlock, kBlocksPerPacket> blocks_{};
  std::uint8_t payload_[kVlp16PacketBytes];
  std::uint8_t position_[kVlp16PositionBytes];
  std::uint32_t ts_ = 0;
  int last_window_ = -1;
};

}  // namespace

SimStats simulate(const World& world, const SimOptions& o, std::ostream* pcap, std::ostream* labels) {
  Run run(world, o, pcap, labels);
  return run.run();
}

}  // namespace lxg::sim
