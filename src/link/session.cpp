#include "lxguard/link/session.h"

#include <cstring>
#include <limits>

#include "lxguard/base/byte_io.h"

namespace lxg {
namespace {

constexpr std::size_t kOffType = 5;
constexpr std::size_t kOffKeyId = 6;
constexpr std::size_t kOffNode = 8;
constexpr std::size_t kOffSession = 12;
constexpr std::size_t kTagBytes = kSha256DigestBytes;
constexpr char kInfo[] = "lxguard session v1";

std::uint64_t load_le64(const std::uint8_t* p) {
  return (std::uint64_t{load_le32(p + 4)} << 32) | load_le32(p);
}
void store_le64(std::uint8_t* p, std::uint64_t v) {
  store_le32(p, static_cast<std::uint32_t>(v));
  store_le32(p + 4, static_cast<std::uint32_t>(v >> 32));
}

struct Header {
  FrameType type = FrameType::kChallenge;
  std::uint16_t key_id = 0;
  std::uint32_t node_id = 0;
  std::uint64_t session_id = 0;
};

void write_header(MutableByteSpan out, const Header& h) {
  ByteWriter w(out);
  w.bytes(kSessionMagic, sizeof kSessionMagic);
  w.u8(kSessionVersion);
  w.u8(static_cast<std::uint8_t>(h.type));
  w.u16(h.key_id);
  w.u32(h.node_id);
  w.u64(h.session_id);
}

// Framing of the header alone: magic, version, a known type, and the size that type requires.
Reject read_header(ByteSpan d, Header* h) {
  if (d.size() < kSessionHeaderBytes) return Reject::kTruncated;
  if (std::memcmp(d.data(), kSessionMagic, sizeof kSessionMagic) != 0) return Reject::kBadMagic;
  if (d[4] != kSessionVersion) return Reject::kBadVersion;
  const std::uint8_t type = d[kOffType];
  if (type < 1 || type > 5) return Reject::kBadFrame;
  h->type = static_cast<FrameType>(type);
  h->key_id = load_le16(d.data() + kOffKeyId);
  h->node_id = load_le32(d.data() + kOffNode);
  h->session_id = load_le64(d.data() + kOffSession);
  std::size_t need = 0;
  switch (h->type) {
    case FrameType::kChallenge: need = kChallengeBytes; break;
    case FrameType::kAnswer: need = kAnswerBytes; break;
    case FrameType::kConfirm: need = kConfirmBytes; break;
    case FrameType::kNoSession: need = kNoSessionBytes; break;
    case FrameType::kAlert: return Reject::kNone;  // sized by the alert inside
  }
  if (d.size() < need) return Reject::kTruncated;
  if (d.size() > need) return Reject::kOversized;
  return Reject::kNone;
}

void tag(HmacSha256& mac, ByteSpan covered, std::uint8_t* out) {
  mac.reset();
  mac.update(covered);
  mac.finish(out);
}

bool tag_ok(HmacSha256& mac, ByteSpan d) {
  std::uint8_t t[kTagBytes];
  tag(mac, d.first(d.size() - kTagBytes), t);
  return constant_time_equal(t, d.data() + d.size() - kTagBytes, kTagBytes);
}

bool key_size_ok(ByteSpan key) { return key.size() >= kMinKeyBytes && key.size() <= kMaxSessionKeyBytes; }

std::uint64_t sat_add(std::uint64_t a, std::uint64_t b) {
  return a > std::numeric_limits<std::uint64_t>::max() - b ? std::numeric_limits<std::uint64_t>::max() : a + b;
}

// Drift allowance for `elapsed_us`; the elapsed time is capped (2^40 us, 12.7 days, far beyond
// any session) so that the product cannot overflow.
std::uint64_t drift_us(std::uint64_t elapsed_us, std::uint32_t ppm) {
  if (elapsed_us > (std::uint64_t{1} << 40)) elapsed_us = std::uint64_t{1} << 40;
  return elapsed_us * ppm / 1000000u + 1;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Keys

Status KeyRing::install(std::uint16_t id, ByteSpan key) {
  if (!key_size_ok(key)) return Status(StatusCode::kInvalidArgument, "session: key must be 32..64 bytes");
  KeySlot* slot = nullptr;
  for (KeySlot& s : slots_)
    if (s.used && s.id == id) slot = &s;
  for (KeySlot& s : slots_)
    if (!slot && !s.used) slot = &s;
  if (!slot)
    return Status(StatusCode::kResourceExhausted, "session: two keys held already, retire one first");
  secure_wipe(slot->bytes, sizeof slot->bytes);
  std::memcpy(slot->bytes, key.data(), key.size());
  slot->size = key.size();
  slot->id = id;
  slot->used = true;
  order_[slot - slots_] = ++installs_;
  return Status::ok();
}

Status KeyRing::retire(std::uint16_t id) {
  for (KeySlot& s : slots_)
    if (s.used && s.id == id) {
      secure_wipe(&s, sizeof s);
      s = KeySlot{};
      return Status::ok();
    }
  return Status(StatusCode::kNotFound, "session: no key with that id");
}

const KeySlot* KeyRing::find(std::uint16_t id) const {
  for (const KeySlot& s : slots_)
    if (s.used && s.id == id) return &s;
  return nullptr;
}

const KeySlot* KeyRing::newest() const {
  const KeySlot* best = nullptr;
  std::uint32_t at = 0;
  for (std::size_t i = 0; i < kMaxSessionKeys; ++i)
    if (slots_[i].used && order_[i] >= at) {
      best = &slots_[i];
      at = order_[i];
    }
  return best;
}

const KeySlot* KeyRing::other(std::uint16_t id) const {
  for (const KeySlot& s : slots_)
    if (s.used && s.id != id) return &s;
  return nullptr;
}

std::size_t KeyRing::size() const {
  std::size_t n = 0;
  for (const KeySlot& s : slots_) n += s.used ? 1 : 0;
  return n;
}

SessionSecrets derive_session(ByteSpan long_term_key, std::uint32_t node_id, std::uint16_t key_id,
                              const std::uint8_t* rt, const std::uint8_t* rn) {
  std::uint8_t salt[2 * kSessionNonceBytes];
  std::memcpy(salt, rt, kSessionNonceBytes);
  std::memcpy(salt + kSessionNonceBytes, rn, kSessionNonceBytes);
  std::uint8_t info[sizeof kInfo - 1 + 6];
  std::memcpy(info, kInfo, sizeof kInfo - 1);
  store_le32(info + sizeof kInfo - 1, node_id);
  store_le16(info + sizeof kInfo - 1 + 4, key_id);
  std::uint8_t okm[40];
  SessionSecrets s;
  if (hkdf_sha256(ByteSpan(salt, sizeof salt), long_term_key, ByteSpan(info, sizeof info),
                  MutableByteSpan(okm, sizeof okm))) {
    std::memcpy(s.key, okm, sizeof s.key);
    s.id = load_le64(okm + 32);
  }
  if (s.id == 0) s.id = 1;  // 0 means "no session" on the wire
  secure_wipe(okm, sizeof okm);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Node

Status SessionNode::init(std::uint32_t node_id, std::uint32_t boot_epoch, std::uint16_t key_id,
                         ByteSpan key, ByteSpan jitter, std::uint32_t heartbeat_ms) {
  ready_ = false;
  if (node_id == 0) return Status(StatusCode::kInvalidArgument, "session node: node id 0");
  if (heartbeat_ms == 0 || heartbeat_ms > kMaxHeartbeatMs)
    return Status(StatusCode::kInvalidArgument, "session node: heartbeat must be 1..1000 ms");
  keys_ = KeyRing{};
  LXG_TRY(keys_.install(key_id, key));
  node_id_ = node_id;
  epoch_ = boot_epoch;
  counter_ = 0;
  period_us_ = std::uint64_t{heartbeat_ms} * 1000;
  last_sent_us_ = 0;
  last_answer_us_ = 0;
  answered_any_ = false;
  sent_any_ = false;
  active_ = Slot{};
  pending_ = Slot{};
  counters_ = SessionNodeCounters{};
  // Seed: the key (secret), then epoch and node id (never the same twice), then the jitter.
  std::uint8_t personal[8];
  store_le32(personal, boot_epoch);
  store_le32(personal + 4, node_id);
  drbg_.instantiate(key, ByteSpan(personal, sizeof personal), jitter);
  ready_ = true;
  return Status::ok();
}

Status SessionNode::install_key(std::uint16_t key_id, ByteSpan key) {
  LXG_TRY(keys_.install(key_id, key));
  drbg_.stir(key);  // the new key's secrecy now protects the nonces too
  if (active_.live && active_.key_id == key_id) active_.live = false;  // same id, other bytes
  if (pending_.live && pending_.key_id == key_id) pending_.live = false;
  return Status::ok();
}

Status SessionNode::retire_key(std::uint16_t key_id) {
  LXG_TRY(keys_.retire(key_id));
  if (active_.live && active_.key_id == key_id) active_ = Slot{};
  if (pending_.live && pending_.key_id == key_id) pending_ = Slot{};
  return Status::ok();
}

Result<std::size_t> SessionNode::on_datagram(ByteSpan d, std::uint64_t node_time_us, MutableByteSpan reply) {
  auto refuse = [this](const char* why) -> Status {
    if (counters_.ignored != std::numeric_limits<std::uint32_t>::max()) ++counters_.ignored;
    return Status(StatusCode::kMalformed, why);
  };
  if (!ready_) return Status(StatusCode::kFailedPrecondition, "session node: not initialised");
  Header h;
  if (read_header(d, &h) != Reject::kNone) return refuse("session node: not a valid session frame");
  if (h.node_id != node_id_) return refuse("session node: frame for another node");
  const KeySlot* key = keys_.find(h.key_id);
  if (!key) return refuse("session node: unknown key id");

  if (h.type == FrameType::kChallenge) {
    if (reply.size() < kAnswerBytes) return Status(StatusCode::kResourceExhausted, "session node: reply buffer too small");
    if (answered_any_ && node_time_us >= last_answer_us_ && node_time_us - last_answer_us_ < kMinAnswerGapUs)
      return refuse("session node: challenges too close together (rate limit)");
    const std::uint8_t* rt = d.data() + kSessionHeaderBytes;
    std::uint8_t rn[kSessionNonceBytes];
    std::uint8_t when[8];
    store_le64(when, node_time_us);
    // The train's nonce and the time go in as additional input: unpredictable to anyone who
    // does not know the state, and never the same twice.
    std::uint8_t extra[kSessionNonceBytes + 8];
    std::memcpy(extra, rt, kSessionNonceBytes);
    std::memcpy(extra + kSessionNonceBytes, when, 8);
    if (!drbg_.generate(MutableByteSpan(rn, sizeof rn), ByteSpan(extra, sizeof extra)))
      return Status(StatusCode::kInternal, "session node: nonce generator exhausted");
    SessionSecrets s = derive_session(ByteSpan(key->bytes, key->size), node_id_, h.key_id, rt, rn);
    pending_.mac.set_key(ByteSpan(s.key, sizeof s.key));
    pending_.id = s.id;
    pending_.key_id = h.key_id;
    pending_.opened_us = node_time_us;
    pending_.live = true;
    secure_wipe(s.key, sizeof s.key);

    write_header(reply, Header{FrameType::kAnswer, h.key_id, node_id_, s.id});
    ByteWriter w(reply.subspan(kSessionHeaderBytes));
    w.bytes(rt, kSessionNonceBytes);
    w.bytes(rn, kSessionNonceBytes);
    w.u64(node_time_us);
    w.u64((std::uint64_t{epoch_} << 32) | counter_);  // the session's alerts continue above it
    tag(pending_.mac, reply.first(kAnswerBytes - kTagBytes), reply.data() + kAnswerBytes - kTagBytes);
    if (counters_.challenges != std::numeric_limits<std::uint32_t>::max()) ++counters_.challenges;
    last_answer_us_ = node_time_us;
    answered_any_ = true;
    return kAnswerBytes;
  }
  if (h.type == FrameType::kConfirm) {
    // A repeated confirm of the live session is harmless (the train repeats until it sees an
    // alert of the session): accept it silently.
    if (active_.live && h.session_id == active_.id && h.key_id == active_.key_id && tag_ok(active_.mac, d))
      return std::size_t{0};
    if (!pending_.live || h.session_id != pending_.id || h.key_id != pending_.key_id)
      return refuse("session node: confirm of no pending session");
    if (node_time_us < pending_.opened_us || node_time_us - pending_.opened_us > kPendingSessionUs) {
      pending_ = Slot{};
      return refuse("session node: confirm after the pending session expired");
    }
    if (!tag_ok(pending_.mac, d)) return refuse("session node: confirm with a bad tag");
    active_ = pending_;
    pending_ = Slot{};
    if (counters_.sessions != std::numeric_limits<std::uint32_t>::max()) ++counters_.sessions;
    return std::size_t{0};
  }
  return refuse("session node: not a frame the train sends");
}

Result<std::size_t> SessionNode::send(Alert& a, std::uint64_t node_time_us, MutableByteSpan out) {
  if (!ready_) return Status(StatusCode::kFailedPrecondition, "session node: not initialised");
  if (out.size() < kMaxSessionFrameBytes)
    return Status(StatusCode::kResourceExhausted, "session node: output buffer too small");
  if (counter_ == std::numeric_limits<std::uint32_t>::max())
    return Status(StatusCode::kResourceExhausted,
                  "session node: sequence counter exhausted, reboot into a new epoch");
  if (sent_any_ && node_time_us < last_sent_us_)
    return Status(StatusCode::kInvalidArgument, "session node: node time went backwards");
  const std::uint64_t seq = (std::uint64_t{epoch_} << 32) | (std::uint64_t{counter_} + 1);
  std::size_t n = 0;
  if (active_.live) {
    a.node_id = node_id_;
    a.sequence = seq;
    a.node_time_us = node_time_us;
    write_header(out, Header{FrameType::kAlert, active_.key_id, node_id_, active_.id});
    LXG_ASSIGN_OR_RETURN(n, encode_alert_framed(a, active_.mac, out, kSessionHeaderBytes));
  } else {
    const KeySlot* key = keys_.newest();
    if (!key) return Status(StatusCode::kFailedPrecondition, "session node: no key");
    write_header(out, Header{FrameType::kNoSession, key->id, node_id_, 0});
    ByteWriter w(out.subspan(kSessionHeaderBytes));
    w.u64(seq);
    w.u64(node_time_us);
    w.u8(static_cast<std::uint8_t>(a.state));
    w.u8(0);
    w.u16(static_cast<std::uint16_t>(a.fault));
    HmacSha256 mac(ByteSpan(key->bytes, key->size));
    tag(mac, out.first(kNoSessionBytes - kTagBytes), out.data() + kNoSessionBytes - kTagBytes);
    n = kNoSessionBytes;
  }
  ++counter_;
  last_sent_us_ = node_time_us;
  sent_any_ = true;
  return n;
}

bool SessionNode::heartbeat_due(std::uint64_t node_time_us) const {
  return !sent_any_ || node_time_us < last_sent_us_ || node_time_us - last_sent_us_ >= period_us_;
}

// ---------------------------------------------------------------------------------------------
// Train

Status SessionTrain::init(const TrainSettings& settings, std::uint16_t key_id, ByteSpan key,
                          ByteSpan seed, std::uint64_t now_us) {
  ready_ = false;
  if (settings.node_id == 0) return Status(StatusCode::kInvalidArgument, "session train: node id 0");
  if (settings.freshness_us == 0 || settings.silence_us == 0 || settings.retry_us == 0 ||
      settings.rekey_us == 0)
    return Status(StatusCode::kInvalidArgument, "session train: windows must be > 0");
  if (settings.retry_us >= settings.freshness_us)
    return Status(StatusCode::kInvalidArgument,
                  "session train: retry (the longest round trip) must be below the freshness window");
  if (settings.rekey_us >= settings.max_session_us)
    return Status(StatusCode::kInvalidArgument, "session train: rekey must come before the session expires");
  if (seed.size() < 32) return Status(StatusCode::kInvalidArgument, "session train: seed below 32 bytes");
  keys_ = KeyRing{};
  LXG_TRY(keys_.install(key_id, key));
  settings_ = settings;
  drbg_.instantiate(seed, key);
  challenge_ = Challenge{};
  current_ = Session{};
  previous_ = Session{};
  confirm_due_ = false;
  rekey_now_ = false;
  attempts_ = 0;
  counters_ = TrainCounters{};
  last_valid_us_ = now_us;
  silent_ = false;
  ready_ = true;
  return Status::ok();
}

Status SessionTrain::install_key(std::uint16_t key_id, ByteSpan key) {
  LXG_TRY(keys_.install(key_id, key));
  if (current_.live && current_.key_id == key_id) current_ = Session{};
  if (previous_.live && previous_.key_id == key_id) previous_ = Session{};
  return Status::ok();
}

Status SessionTrain::retire_key(std::uint16_t key_id) {
  LXG_TRY(keys_.retire(key_id));
  if (current_.live && current_.key_id == key_id) current_ = Session{};
  if (previous_.live && previous_.key_id == key_id) previous_ = Session{};
  if (challenge_.open && challenge_.key_id == key_id) challenge_.open = false;
  return Status::ok();
}

Reject SessionTrain::reject(Reject r) {
  std::uint32_t& c = counters_.receiver.rejected[static_cast<std::size_t>(r)];
  if (c != std::numeric_limits<std::uint32_t>::max()) ++c;
  return r;
}

Result<std::size_t> SessionTrain::poll(std::uint64_t now_us, MutableByteSpan out) {
  if (!ready_) return Status(StatusCode::kFailedPrecondition, "session train: not initialised");
  if (out.size() < kChallengeBytes) return Status(StatusCode::kResourceExhausted, "session train: buffer too small");
  if (current_.live && now_us - current_.t0_us > settings_.max_session_us) current_ = Session{};
  if (previous_.live && now_us - previous_.t0_us > settings_.max_session_us) previous_ = Session{};

  if (confirm_due_ && current_.live && !current_.confirmed) {
    if (now_us - confirm_sent_us_ < settings_.retry_us) return std::size_t{0};
    if (now_us - current_.t0_us > kPendingSessionUs) {
      // The node never switched (its pending session has expired by now): start again.
      current_ = previous_;
      previous_ = Session{};
      confirm_due_ = false;
    } else {
      if (out.size() < kConfirmBytes) return Status(StatusCode::kResourceExhausted, "session train: buffer too small");
      write_header(out, Header{FrameType::kConfirm, current_.key_id, settings_.node_id, current_.id});
      tag(current_.mac, out.first(kSessionHeaderBytes), out.data() + kSessionHeaderBytes);
      confirm_sent_us_ = now_us;
      return kConfirmBytes;
    }
  }

  const bool renewal_due = !current_.live || rekey_now_ || now_us - current_.t0_us >= settings_.rekey_us;
  if (!renewal_due) return std::size_t{0};
  if (challenge_.open && now_us - challenge_.sent_us < settings_.retry_us) return std::size_t{0};
  // A new challenge (a retry draws a new Rt: a late answer to the old one is then unexpected).
  const KeySlot* key = keys_.newest();
  if (key && (attempts_ & 1u) == 1u && keys_.other(key->id)) key = keys_.other(key->id);
  if (!key) return Status(StatusCode::kFailedPrecondition, "session train: no key");
  std::uint8_t when[8];
  store_le64(when, now_us);
  if (!drbg_.generate(MutableByteSpan(challenge_.rt, kSessionNonceBytes), ByteSpan(when, sizeof when)))
    return Status(StatusCode::kInternal, "session train: nonce generator exhausted");
  challenge_.key_id = key->id;
  challenge_.sent_us = now_us;
  challenge_.open = true;
  rekey_now_ = false;
  ++attempts_;
  write_header(out, Header{FrameType::kChallenge, key->id, settings_.node_id, 0});
  std::memcpy(out.data() + kSessionHeaderBytes, challenge_.rt, kSessionNonceBytes);
  if (counters_.challenges != std::numeric_limits<std::uint32_t>::max()) ++counters_.challenges;
  return kChallengeBytes;
}

TrainOutcome SessionTrain::on_answer(ByteSpan d, std::uint64_t now_us) {
  const Header h{FrameType::kAnswer, load_le16(d.data() + kOffKeyId), load_le32(d.data() + kOffNode),
                 load_le64(d.data() + kOffSession)};
  const std::uint8_t* rt = d.data() + kSessionHeaderBytes;
  if (!challenge_.open || h.key_id != challenge_.key_id ||
      !constant_time_equal(rt, challenge_.rt, kSessionNonceBytes))
    return {TrainEvent::kRejected, reject(Reject::kUnexpected)};
  const KeySlot* key = keys_.find(h.key_id);
  if (!key) return {TrainEvent::kRejected, reject(Reject::kUnknownKey)};
  const std::uint8_t* rn = rt + kSessionNonceBytes;
  SessionSecrets s = derive_session(ByteSpan(key->bytes, key->size), settings_.node_id, h.key_id, rt, rn);
  HmacSha256 mac(ByteSpan(s.key, sizeof s.key));
  secure_wipe(s.key, sizeof s.key);
  if (s.id != h.session_id || !tag_ok(mac, d)) return {TrainEvent::kRejected, reject(Reject::kBadMac)};
  if (now_us - challenge_.sent_us > settings_.retry_us) {
    challenge_.open = false;  // the next poll retries at once
    challenge_.sent_us = 0;
    return {TrainEvent::kRejected, reject(Reject::kLateAnswer)};
  }
  Session next;
  next.mac = mac;
  next.id = s.id;
  next.key_id = h.key_id;
  next.t0_us = challenge_.sent_us;
  next.tn0_us = load_le64(rn + kSessionNonceBytes);
  next.last_seq = load_le64(rn + kSessionNonceBytes + 8);
  next.last_node_us = next.tn0_us;
  next.live = true;
  if (current_.live && current_.confirmed) previous_ = current_;
  current_ = next;
  challenge_.open = false;
  confirm_due_ = true;
  confirm_sent_us_ = now_us - settings_.retry_us;  // the confirm is due at once
  attempts_ = 0;
  if (counters_.sessions != std::numeric_limits<std::uint32_t>::max()) ++counters_.sessions;
  return {TrainEvent::kSessionOpen, Reject::kNone};
}

Reject SessionTrain::check_alert_in(Session& s, ByteSpan d, std::uint64_t now_us, Alert* out) {
  const Reject framing = verify_alert_framed(d, kSessionHeaderBytes, s.mac, settings_.node_id, out);
  if (framing != Reject::kNone) return framing;
  if (now_us - s.t0_us > settings_.max_session_us) return Reject::kExpired;
  const std::uint64_t seq = out->sequence;
  if (seq == s.last_seq && s.confirmed) return Reject::kReplayed;
  if (seq <= s.last_seq) return Reject::kOldSequence;
  // Node time against the train's clock since the challenge (session.h "Freshness").
  const std::uint64_t nt = out->node_time_us;
  if (nt < s.last_node_us) return Reject::kClockJump;  // before the session, or backwards
  const std::uint64_t node_elapsed = nt - s.tn0_us;
  const std::uint64_t train_elapsed = now_us - s.t0_us;
  const std::uint64_t drift = drift_us(train_elapsed, settings_.drift_ppm);
  if (node_elapsed > sat_add(sat_add(train_elapsed, drift), kClockSlackUs)) return Reject::kClockJump;
  if (train_elapsed > sat_add(sat_add(node_elapsed, drift), settings_.freshness_us)) return Reject::kStale;
  const std::uint64_t step = seq - s.last_seq;
  if (step > kSequenceSlack + (nt - s.last_node_us) / kMinMessageGapUs) return Reject::kSequenceJump;
  // Accepted: commit.
  if (step > 1) {
    const std::uint64_t missing = step - 1;
    const std::uint64_t room = std::numeric_limits<std::uint32_t>::max() - counters_.receiver.sequence_gaps;
    if (s.confirmed) counters_.receiver.sequence_gaps += static_cast<std::uint32_t>(missing < room ? missing : room);
  }
  s.last_seq = seq;
  s.last_node_us = nt;
  s.confirmed = true;
  return Reject::kNone;
}

TrainOutcome SessionTrain::accept(ByteSpan d, std::uint64_t now_us, Alert* out) {
  if (!ready_) return {TrainEvent::kRejected, reject(Reject::kNotReady)};
  if (d.size() > kMaxSessionFrameBytes) return {TrainEvent::kRejected, reject(Reject::kOversized)};
  Header h;
  const Reject framing = read_header(d, &h);
  if (framing != Reject::kNone) return {TrainEvent::kRejected, reject(framing)};
  if (h.node_id != settings_.node_id) return {TrainEvent::kRejected, reject(Reject::kWrongNode)};
  if (!keys_.find(h.key_id)) return {TrainEvent::kRejected, reject(Reject::kUnknownKey)};

  switch (h.type) {
    case FrameType::kAnswer: return on_answer(d, now_us);
    case FrameType::kNoSession: {
      const KeySlot* key = keys_.find(h.key_id);
      HmacSha256 mac(ByteSpan(key->bytes, key->size));
      if (!tag_ok(mac, d)) return {TrainEvent::kRejected, reject(Reject::kBadMac)};
      // The node has no session: if the train believes in one, the node rebooted (or this is a
      // replay: harmless, it only asks for a renewal). Keep the session, challenge now.
      if (current_.live && current_.confirmed && !challenge_.open) rekey_now_ = true;
      if (counters_.no_session_beats != std::numeric_limits<std::uint32_t>::max()) ++counters_.no_session_beats;
      return {TrainEvent::kRejected, reject(Reject::kNoSession)};
    }
    case FrameType::kAlert: break;
    default: return {TrainEvent::kRejected, reject(Reject::kBadFrame)};  // a train's frame
  }

  Session* s = nullptr;
  if (current_.live && h.session_id == current_.id && h.key_id == current_.key_id) s = &current_;
  else if (previous_.live && h.session_id == previous_.id && h.key_id == previous_.key_id) s = &previous_;
  if (!s) return {TrainEvent::kRejected, reject(Reject::kWrongSession)};
  const Reject why = check_alert_in(*s, d, now_us, out);
  if (why != Reject::kNone) return {TrainEvent::kRejected, reject(why)};
  if (s == &current_ && previous_.live) previous_ = Session{};  // the node has switched
  if (s == &current_) confirm_due_ = false;
  last_valid_us_ = now_us;
  silent_ = false;
  if (counters_.receiver.accepted != std::numeric_limits<std::uint32_t>::max()) ++counters_.receiver.accepted;
  return {TrainEvent::kAlert, Reject::kNone};
}

std::uint64_t SessionTrain::silent_for_us(std::uint64_t now_us) const {
  return now_us > last_valid_us_ ? now_us - last_valid_us_ : 0;
}

bool SessionTrain::check_silence(std::uint64_t now_us) {
  const bool silent = !ready_ || silent_for_us(now_us) > settings_.silence_us;
  if (silent && !silent_) ++counters_.receiver.silences;
  silent_ = silent;
  return silent;
}

}  // namespace lxg
