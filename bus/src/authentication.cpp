#include "vine/bus/authentication.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "vine/demand.hpp"

namespace vine::bus {
namespace {

static_assert(BusKey::kBytes == crypto_auth_hmacsha512256_KEYBYTES);
static_assert(kTrailerMacBytes == crypto_auth_hmacsha512256_BYTES);
static_assert(kTrailerMagicOffset + 4 == kAuthenticationTrailerBytes);

void initialiseSodium() {
  if (sodium_init() < 0) throw std::runtime_error("libsodium could not initialise");
}

void putBigEndian(std::uint8_t* out, std::uint64_t value) {
  for (int i = 7; i >= 0; --i, value >>= 8) out[i] = static_cast<std::uint8_t>(value & 0xff);
}

std::uint64_t getBigEndian(const std::uint8_t* in) {
  std::uint64_t value = 0;
  for (int i = 0; i < 8; ++i) value = (value << 8) | in[i];
  return value;
}

std::string octalMode(mode_t mode) {
  char text[8];
  std::snprintf(text, sizeof text, "%04o", static_cast<unsigned>(mode & 07777));
  return text;
}

// Reads the whole key file through one descriptor, after checking what it is and who may read it.
std::string readPrivateFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    throw InvalidInput(path + ": cannot open the bus key (" + std::strerror(errno) +
                       "); make one with `vine key new " + path + "` (docs/security.md)");
  }
  struct stat info {};
  std::string text;
  std::string problem;
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode)) {
    problem = "the bus key is not a regular file";
  } else if ((info.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    problem = "the bus key is accessible to group or others (mode " + octalMode(info.st_mode) +
              "): it must be readable by its owner only (chmod 600 " + path + ")";
  } else if (info.st_uid != ::geteuid()) {
    problem = "the bus key belongs to uid " + std::to_string(info.st_uid) + ", not to this user (uid " +
              std::to_string(::geteuid()) + ")";
  } else {
    char buffer[256];
    ssize_t got = 0;
    while ((got = ::read(fd, buffer, sizeof buffer)) > 0 && text.size() < 4096) text.append(buffer, static_cast<std::size_t>(got));
    sodium_memzero(buffer, sizeof buffer);
  }
  ::close(fd);
  if (!problem.empty()) throw InvalidInput(path + ": " + problem);
  return text;
}

}  // namespace

std::int64_t systemClockUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

BusKey::BusKey(const std::array<std::uint8_t, kBytes>& bytes) : bytes_(bytes) {
  initialiseSodium();
  std::array<std::uint8_t, crypto_generichash_BYTES> digest{};
  crypto_generichash(digest.data(), digest.size(), bytes_.data(), bytes_.size(), nullptr, 0);
  std::copy_n(digest.begin(), id_.size(), id_.begin());
}

BusKey::~BusKey() { sodium_memzero(bytes_.data(), bytes_.size()); }

BusKey BusKey::fromBytes(const std::array<std::uint8_t, kBytes>& bytes) { return BusKey(bytes); }

BusKey BusKey::load(const std::string& path) {
  std::string text = readPrivateFile(path);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  std::array<std::uint8_t, kBytes> bytes{};
  std::size_t decoded = 0;
  const bool ok = text.size() == 2 * kBytes &&
                  sodium_hex2bin(bytes.data(), bytes.size(), text.data(), text.size(), nullptr, &decoded, nullptr) == 0 &&
                  decoded == kBytes;
  sodium_memzero(text.data(), text.size());
  if (!ok) throw InvalidInput(path + ": the bus key must be 64 hex digits (32 bytes; `vine key new FILE` makes one)");
  BusKey key(bytes);
  sodium_memzero(bytes.data(), bytes.size());
  return key;
}

BusKey BusKey::generate(const std::string& path) {
  initialiseSodium();
  std::array<std::uint8_t, kBytes> bytes{};
  crypto_auth_hmacsha512256_keygen(bytes.data());
  std::array<char, 2 * kBytes + 1> hex{};
  sodium_bin2hex(hex.data(), hex.size(), bytes.data(), bytes.size());
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) throw InvalidInput(path + ": cannot create the bus key (" + std::strerror(errno) + ")");
  std::string text(hex.data(), 2 * kBytes);
  text += '\n';
  const bool written = ::fchmod(fd, 0600) == 0 && ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ::close(fd);
  sodium_memzero(text.data(), text.size());
  sodium_memzero(hex.data(), hex.size());
  if (!written) throw std::runtime_error(path + ": writing the bus key failed");
  BusKey key(bytes);
  sodium_memzero(bytes.data(), bytes.size());
  return key;
}

void AuthenticationOptions::validate() const {
  if (!std::isfinite(freshness_window_ms) || freshness_window_ms <= 0.0) {
    throw InvalidInput("freshness_window_ms: must be finite and > 0");
  }
}

AuthenticatedBus::AuthenticatedBus(MessageBus& inner, const BusKey& key, Clock clock,
                                   const AuthenticationOptions& options)
    : inner_(inner), key_(key), clock_(std::move(clock)), options_(options) {
  options_.validate();
  VINE_DEMAND(clock_ != nullptr);
  sender_id_ = options_.sender_id;
  while (sender_id_ == 0) randombytes_buf(&sender_id_, sizeof sender_id_);
}

void AuthenticatedBus::computeMac(const std::string& channel, const std::uint8_t* lcm_bytes, std::size_t lcm_size,
                                  const std::uint8_t* trailer, std::uint8_t* mac_out) const {
  crypto_auth_hmacsha512256_state state;
  crypto_auth_hmacsha512256_init(&state, key_.bytes(), BusKey::kBytes);
  // The channel name with its terminating 0: a message signed for one channel is refused on another.
  crypto_auth_hmacsha512256_update(&state, reinterpret_cast<const unsigned char*>(channel.c_str()), channel.size() + 1);
  crypto_auth_hmacsha512256_update(&state, lcm_bytes, lcm_size);
  crypto_auth_hmacsha512256_update(&state, trailer, kTrailerMacOffset);
  crypto_auth_hmacsha512256_final(&state, mac_out);
}

void AuthenticatedBus::publishRaw(const std::string& channel, const void* data, std::size_t size) {
  send_buffer_.resize(size + kAuthenticationTrailerBytes);
  std::memcpy(send_buffer_.data(), data, size);
  std::uint8_t* trailer = send_buffer_.data() + size;
  std::memcpy(trailer + kTrailerKeyIdOffset, key_.id().data(), key_.id().size());
  putBigEndian(trailer + kTrailerSenderOffset, sender_id_);
  putBigEndian(trailer + kTrailerCounterOffset, ++counter_);
  putBigEndian(trailer + kTrailerSendUtimeOffset, static_cast<std::uint64_t>(clock_()));
  computeMac(channel, send_buffer_.data(), size, trailer, trailer + kTrailerMacOffset);
  std::memcpy(trailer + kTrailerMagicOffset, kTrailerMagic, sizeof kTrailerMagic);
  inner_.publishRaw(channel, send_buffer_.data(), send_buffer_.size());
}

void AuthenticatedBus::subscribeRaw(const std::string& channel, RawHandler handler) {
  auto [it, inserted] = patterns_.try_emplace(channel);
  if (inserted) {
    it->second = std::make_unique<Pattern>();
    it->second->senders.reserve(kMaxSenders);
    Pattern* pattern = it->second.get();
    inner_.subscribeRaw(channel, [this, pattern](const std::string& name, const std::uint8_t* data, std::size_t size) {
      onMessage(*pattern, name, data, size);
    });
  }
  it->second->handlers.push_back(std::move(handler));
}

std::int64_t* AuthenticatedBus::checkFresh(Pattern& pattern, const std::uint8_t* trailer, std::int64_t now_us) {
  const auto send_utime = static_cast<std::int64_t>(getBigEndian(trailer + kTrailerSendUtimeOffset));
  const double age_ms = (static_cast<double>(now_us) - static_cast<double>(send_utime)) * 1e-3;
  if (std::abs(age_ms) > options_.freshness_window_ms) return &pattern.counters.stale;
  const std::uint64_t sender = getBigEndian(trailer + kTrailerSenderOffset);
  const std::uint64_t counter = getBigEndian(trailer + kTrailerCounterOffset);
  const std::uint8_t* mac = trailer + kTrailerMacOffset;
  auto known = std::find_if(pattern.senders.begin(), pattern.senders.end(),
                            [sender](const SenderState& s) { return s.sender_id == sender; });
  if (known != pattern.senders.end()) {
    if (counter == known->last_counter) {
      const bool same = sodium_memcmp(mac, known->last_mac.data(), kTrailerMacBytes) == 0;
      return same ? &pattern.counters.replayed : &pattern.counters.conflicting;
    }
    if (counter < known->last_counter) return &pattern.counters.replayed;
  } else if (pattern.senders.size() < kMaxSenders) {
    known = pattern.senders.insert(pattern.senders.end(), SenderState{});
  } else {  // full: forget the sender heard from least recently
    known = std::min_element(pattern.senders.begin(), pattern.senders.end(), [](const SenderState& a, const SenderState& b) {
      return a.last_accepted_utime < b.last_accepted_utime;
    });
  }
  known->sender_id = sender;
  known->last_counter = counter;
  std::memcpy(known->last_mac.data(), mac, kTrailerMacBytes);
  known->last_accepted_utime = now_us;
  return nullptr;
}

void AuthenticatedBus::onMessage(Pattern& pattern, const std::string& channel, const std::uint8_t* data, std::size_t size) {
  if (!hasAuthenticationTrailer(data, size)) {
    ++pattern.counters.unauthenticated;
    return;
  }
  const std::size_t lcm_size = size - kAuthenticationTrailerBytes;
  const std::uint8_t* trailer = data + lcm_size;
  if (std::memcmp(trailer + kTrailerKeyIdOffset, key_.id().data(), key_.id().size()) != 0) {
    ++pattern.counters.wrong_key;
    return;
  }
  std::array<std::uint8_t, kTrailerMacBytes> expected{};
  computeMac(channel, data, lcm_size, trailer, expected.data());
  if (crypto_verify_32(expected.data(), trailer + kTrailerMacOffset) != 0) {
    ++pattern.counters.forged;
    return;
  }
  if (std::int64_t* refusal = checkFresh(pattern, trailer, clock_())) {
    ++*refusal;
    return;
  }
  ++pattern.counters.accepted;
  for (const RawHandler& handler : pattern.handlers) handler(channel, data, lcm_size);
}

RejectionCounters AuthenticatedBus::rejections(const std::string& channel) const {
  const auto it = patterns_.find(channel);
  return it == patterns_.end() ? RejectionCounters{} : it->second->counters;
}

std::int64_t AuthenticatedBus::rejected(const std::string& channel) const { return rejections(channel).total(); }

std::int64_t AuthenticatedBus::rejectedTotal() const {
  std::int64_t total = 0;
  for (const auto& entry : patterns_) total += entry.second->counters.total();
  return total;
}

}  // namespace vine::bus
