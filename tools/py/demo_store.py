"""The demonstration store's on-disk layout (src/store/demo_store.cpp), for tests that write or damage a
store directly with sqlite3: the per-demonstration checksum and the sample record size."""

RECORD_BYTES = 88  # one sample: int64 utime [us], float64 state[8], float64 velocity[2], little-endian


def checksum(blob):
    """FNV-1a 64 of a samples blob, as SQLite's signed int64 (the `checksum` column)."""
    h = 0xCBF29CE484222325
    for x in blob:
        h = ((h ^ x) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h - (1 << 64) if h >= 1 << 63 else h
