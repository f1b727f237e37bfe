"""The bus's authentication trailer (bus/include/vine/bus/authentication_trailer.hpp) written
independently in Python, for tests that play a keyed process or an attacker: HMAC-SHA-512
truncated to 32 bytes is libsodium's crypto_auth (HMAC-SHA-512-256); the key id is the first
4 bytes of BLAKE2b-256(key) (crypto_generichash)."""
import hashlib
import hmac
import os
import struct
import time

MAGIC = b"VNA1"
TRAILER_BYTES = 64


def load_key(path):
    return bytes.fromhex(open(path).read().strip())


def key_id(key):
    return hashlib.blake2b(key, digest_size=32).digest()[:4]


def _mac(key, channel, lcm_bytes, head):
    return hmac.new(key, channel.encode() + b"\0" + lcm_bytes + head, hashlib.sha512).digest()[:32]


class Signer:
    """One sending process: a random sender id and its counter."""

    def __init__(self, key, sender_id=None):
        self.key = key
        self.sender_id = sender_id if sender_id is not None else struct.unpack(">Q", os.urandom(8))[0] or 1
        self.counter = 0

    def sign(self, channel, lcm_bytes, send_utime=None, counter=None):
        if counter is None:
            self.counter += 1
            counter = self.counter
        utime = int(time.time() * 1e6) if send_utime is None else send_utime
        head = key_id(self.key) + struct.pack(">QQq", self.sender_id, counter, utime)
        return lcm_bytes + head + _mac(self.key, channel, lcm_bytes, head) + MAGIC


def verify(key, channel, data):
    """The LCM bytes of a message signed with `key` on `channel`, else None."""
    if len(data) < TRAILER_BYTES + 8 or data[-4:] != MAGIC:
        return None
    lcm_bytes, trailer = data[:-TRAILER_BYTES], data[-TRAILER_BYTES:]
    head, mac = trailer[:28], trailer[28:60]
    if head[:4] != key_id(key) or not hmac.compare_digest(mac, _mac(key, channel, lcm_bytes, head)):
        return None
    return lcm_bytes
