# Independent decoder written from spec/bitstream-entropy.md alone (no code shared with lib/entropy).
# Decodes the golden stream of spec section 6 and checks every value; exit status 0 on success.
# Run by test_entropy (ResidualCoder.ReferenceDecoderAgrees) when python3 is available.
M32 = 0xFFFFFFFF
class Dec:
    def __init__(s, data):
        s.d = data; s.pos = 0; s.pad = 0; s.range = 0xFFFFFFFF; s.code = 0; s.bad = False
        for _ in range(4): s.code = ((s.code << 8) | s.byte()) & M32
    def byte(s):
        if s.pos < len(s.d):
            s.pos += 1; return s.d[s.pos - 1]
        s.pad += 1; return 0
    def norm(s):
        while s.range < (1 << 24):
            if s.code >= s.range: s.bad = True
            s.range = (s.range << 8) & M32; s.code = ((s.code << 8) | s.byte()) & M32
    def bit(s, m):  # m: list [p, updates]
        bound = (s.range >> 15) * m[0]
        shift = 2 + m[1] // 8
        if m[1] < 32: m[1] += 1
        if s.code < bound:
            s.range = bound; m[0] += (32768 - m[0]) >> shift; b = 0
        else:
            s.code -= bound; s.range -= bound; m[0] -= m[0] >> shift; b = 1
        s.norm(); return b
    def direct(s, n):
        v = 0
        for _ in range(n):
            s.range >>= 1
            b = 1 if s.code >= s.range else 0
            if b: s.code -= s.range
            v = (v << 1) | b
            s.norm()
        return v
class Ctx:
    def __init__(s):
        s.zero = [16384, 0]; s.sign = [16384, 0]
        s.unary = [[16384, 0] for _ in range(14)]; s.prefix = [[16384, 0] for _ in range(20)]
def residual(d, c):
    if d.bit(c.zero): return 0
    neg = d.bit(c.sign)
    m = 0
    while m < 14 and d.bit(c.unary[m]): m += 1
    if m == 14:
        n = 0
        while d.bit(c.prefix[min(n, 19)]):
            n += 1
            if n > 30: raise ValueError("corrupt")
        e = ((1 << n) | d.direct(n)) - 1
        m = e + 14
        if m + 1 > 2**31 - 1: raise ValueError("corrupt")
    return -(m + 1) if neg else m + 1
data = bytes.fromhex("836b19b445d9d61f631b3f1904608301cd94eab3a08900bee1f40afdbcb37391703567ef277ee0")
values = [0, 1, -1, 2, -3, 0, 0, 5, 14, 15, -16, 100, -1000, 70000, 2**31-1, -(2**31-1), 0, 1, 1, 1]
d = Dec(data); ctx = [Ctx(), Ctx()]; flag = [16384, 0]
for i, v in enumerate(values):
    got = residual(d, ctx[i % 2]); assert got == v, (i, got, v)
    if i % 5 == 4: assert d.bit(flag) == (1 if i % 3 == 0 else 0)
assert d.direct(10) == 0x2A5
assert not d.bad and d.pad <= 4 and d.code < d.range and d.pos == len(data), (d.bad, d.pad)
print("reference decoder: golden stream OK, padding", d.pad)
