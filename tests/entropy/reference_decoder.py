# Independent decoder written from spec/bitstream-entropy.md alone (no code shared with lib/entropy).
# Decodes the golden chunk of spec section 7 and checks every value; exit status 0 on success.
# Run by test_entropy (ResidualCoder.ReferenceDecoderAgrees) when python3 is available.
M = 32768
L = 65536
INITIAL = [0, 10946, 16420, 21894, 24632, 27369, 28738, 30108, 30793,
           31478, 31821, 32164, 32336, 32508, 32594, 32681, 32768]


def away(d, shift):  # d / 2^shift rounded away from zero
    q = abs(d) // (1 << shift) + (1 if abs(d) % (1 << shift) else 0)
    return q if d > 0 else -q


class Bit:
    def __init__(s): s.p = 16384; s.n = 0
    def find(s, slot): return 1 if slot >= s.p else 0
    def interval(s, b): return (0, s.p) if b == 0 else (s.p, M - s.p)
    def update(s, b):
        shift = 2 + s.n // 8
        if s.n < 32: s.n += 1
        s.p = s.p + ((M - s.p) >> shift) if b == 0 else s.p - (s.p >> shift)


class Sym:
    def __init__(s): s.c = list(INITIAL); s.n = 0
    def find(s, slot): return sum(1 for i in range(1, 16) if s.c[i] <= slot)
    def interval(s, v): return (s.c[v], s.c[v + 1] - s.c[v])
    def update(s, v):
        shift = 3 + s.n // 8
        if s.n < 32: s.n += 1
        for i in range(1, 16):
            t = i if i <= v else M - (16 - i)
            s.c[i] += away(t - s.c[i], shift)
        assert all(s.c[i + 1] > s.c[i] for i in range(16))


class Dec:
    def __init__(s, data):
        assert len(data) >= 8 and len(data) % 2 == 0
        s.d = data; s.pos = 8; s.bad = False
        s.x0 = int.from_bytes(data[0:4], "little"); s.x1 = int.from_bytes(data[4:8], "little")
        assert s.x0 >= L and s.x1 >= L

    def word(s):
        if s.pos + 2 > len(s.d):
            s.bad = True; return 0
        s.pos += 2
        return int.from_bytes(s.d[s.pos - 2:s.pos], "little")

    def symbol(s, model):  # a model with find/interval/update
        slot = s.x0 & (M - 1)
        v = model.find(slot)
        start, freq = model.interval(v)
        assert start <= slot < start + freq
        x = freq * (s.x0 >> 15) + slot - start
        if x < L: x = (x << 16) | s.word()
        s.x0, s.x1 = s.x1, x
        model.update(v)
        return v

    def raw(s, count):
        first = count % 15
        if first == 0: first = min(count, 15)
        value, left, n = 0, count, first
        while left > 0:
            slot = s.x0 & (M - 1)
            v = slot >> (15 - n)
            freq = 1 << (15 - n)
            x = freq * (s.x0 >> 15) + slot - v * freq
            if x < L: x = (x << 16) | s.word()
            s.x0, s.x1 = s.x1, x
            value = (value << n) | v
            left -= n; n = 15
        return value


class Ctx:
    def __init__(s): s.main = Sym(); s.escape = Sym()


def residual(d, c):
    s = d.symbol(c.main)
    if s == 0: return 0
    if s < 15:
        k = (s + 1) // 2
        return k if s % 2 == 1 else -k
    n = d.symbol(c.escape)
    if n == 15: n = 15 + d.raw(4)
    m = ((1 << n) + d.raw(n)) - 1
    negative = d.raw(1)
    magnitude = m + 8
    if magnitude > 2**31 - 1: raise ValueError("corrupt")
    return -magnitude if negative else magnitude


data = bytes.fromhex("00a80600a92f2000f275cc0121991c0e9ef5d53bc9e6dfff5af9ffffdca24fb4ff7fb4055f20")
values = [0, 1, -1, 2, -3, 0, 0, 5, 14, 15, -16, 100, -1000, 70000, 2**31 - 1, -(2**31 - 1), 0, 1, 1, 1]
d = Dec(data); ctx = [Ctx(), Ctx()]; flag = Bit()
for i, v in enumerate(values):
    got = residual(d, ctx[i % 2]); assert got == v, (i, got, v)
    if i % 5 == 4: assert d.symbol(flag) == (1 if i % 3 == 0 else 0)
assert d.raw(10) == 0x2A5
assert not d.bad and d.pos == len(data) and d.x0 == L and d.x1 == L, (d.bad, d.pos, d.x0, d.x1)
print("reference decoder: golden chunk OK")
