"""The demonstration store's on-disk layout (src/store/demo_store.cpp), for tests that write or damage a
store directly with sqlite3: the per-demonstration checksum and the sample record size."""

# One sample of the arm's space, little-endian: schema 2 (since issue 16) int64 utime [us], float64 hand[2],
# start[2], base[2], object[2] [m], velocity[2] [m/s]; schema 1 int64 utime, float64 state[8], velocity[2].
# Both 88 bytes. Another task space: 8 + 8 * (num_points * dim + dim).
RECORD_BYTES = 88


def checksum(blob):
    """FNV-1a 64 of a samples blob, as SQLite's signed int64 (the `checksum` column)."""
    h = 0xCBF29CE484222325
    for x in blob:
        h = ((h ^ x) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h - (1 << 64) if h >= 1 << 63 else h
