# Independent decoder written from spec/bitstream-entropy.md alone (no code shared with lib/entropy).
# Decodes the golden segment body of spec section 8 and checks every value; exit status 0 on success.
# Run by test_entropy (StaticRans.ReferenceDecoderAgrees) when python3 is available.
import sys

TABLE_BITS = 12
M = 1 << TABLE_BITS
L = 1 << 16
STATES = 4
MAX_WEIGHT = 1 << 13

GOLDEN = bytes.fromhex(
    "dfd2f5ef2fd7d7f75f5aeb07d96201003a028c024387c96cba461400695946a1bfd408bfffffc07fff2d00aff80f9422")
VALUES = [0, 1, -1, 2, -3, 0, 0, 5, 14, 15, -16, 100, -1000, 70000,
          2147483647, -2147483647, 0, 1, 1, 1]


class Bits:  # section 3.2: least significant bit of each byte first
    def __init__(s, data): s.d = data; s.pos = 0; s.bad = False
    def get(s, n):
        v = 0
        for i in range(n):
            if s.pos >= 8 * len(s.d):
                s.bad = True
            else:
                v |= ((s.d[s.pos >> 3] >> (s.pos & 7)) & 1) << i
            s.pos += 1
        return v
    def gamma(s):
        n = 0
        while s.get(1) == 0:
            n += 1
            if n > 31 or s.bad:
                s.bad = True
                return 0
        return (1 << n) | s.get(n)


def frequencies(w):  # section 3.1
    total = sum(w)
    if total == 0:
        return [M] + [0] * 15
    f = [0 if x == 0 else max(1, x * M // total) for x in w]
    largest = 0
    for i in range(16):
        if f[i] > f[largest]:
            largest = i
    f[largest] += M - sum(f)
    return f


def read_table(b):  # section 3.2
    w = [0] * 16
    if b.get(1) == 0:
        return frequencies(w)
    last = b.get(4)
    for i in range(last):
        w[i] = b.gamma() - 1
    w[last] = b.gamma()
    if w[last] == 0 or max(w) > MAX_WEIGHT:
        b.bad = True
    return frequencies(w)


class Rans:  # section 4
    def __init__(s, data):
        assert len(data) >= 4 * STATES and len(data) % 2 == 0
        s.d = data; s.pos = 4 * STATES; s.bad = False
        s.x = [int.from_bytes(data[4 * i:4 * i + 4], "little") for i in range(STATES)]
        assert all(x >= L for x in s.x)
        s.i = 0  # symbol counter: symbol i uses state i mod 4

    def step(s, start, freq):
        k = s.i % STATES
        x = s.x[k]
        slot = x & (M - 1)
        assert start <= slot < start + freq
        x = freq * (x >> TABLE_BITS) + slot - start
        if x < L:
            if s.pos + 2 > len(s.d):
                s.bad = True; w = 0
            else:
                w = int.from_bytes(s.d[s.pos:s.pos + 2], "little"); s.pos += 2
            x = (x << 16) | w
        s.x[k] = x
        s.i += 1

    def slot(s): return s.x[s.i % STATES] & (M - 1)

    def symbol(s, f):
        slot = s.slot()
        c = 0
        for v in range(16):
            if c <= slot < c + f[v]:
                s.step(c, f[v])
                return v
            c += f[v]
        raise AssertionError("no interval")

    def raw(s, count):  # section 4.3: first piece count mod 12 bits, then 12-bit pieces
        value = 0
        left = count
        n = count % TABLE_BITS or min(count, TABLE_BITS)
        while left > 0:
            v = s.slot() >> (TABLE_BITS - n)
            s.step(v << (TABLE_BITS - n), 1 << (TABLE_BITS - n))
            value = (value << n) | v
            left -= n
            n = TABLE_BITS
        return value


def residual(r, main, escape):  # section 5
    s = r.symbol(main)
    if s == 0:
        return 0
    if s < 15:
        k = (s + 1) // 2
        return k if s % 2 else -k
    n = r.symbol(escape)
    if n == 15:
        n += r.raw(4)
    m = (1 << n) + r.raw(n) - 1
    negative = r.raw(1)
    magnitude = m + 8
    assert magnitude <= 2 ** 31 - 1
    return -magnitude if negative else magnitude


def main():
    b = Bits(GOLDEN)
    tables = [read_table(b) for _ in range(3)]
    assert not b.bad
    block = (b.pos + 7) // 8
    r = Rans(GOLDEN[block:])
    for i, want in enumerate(VALUES):
        got = residual(r, tables[i % 2], tables[2])
        if got != want:
            print("reference decoder: value %d is %d, expected %d" % (i, got, want))
            return 1
    if r.raw(10) != 0x2A5:
        print("reference decoder: raw field wrong")
        return 1
    if r.bad or r.pos != len(r.d) or r.x != [L] * STATES:
        print("reference decoder: chunk does not end as a valid one must")
        return 1
    print("reference decoder: golden segment OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
