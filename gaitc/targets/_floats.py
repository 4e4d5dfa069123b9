"""Floats to text in numpy, byte for byte as Python writes them: ``repr`` (JSON) and ``'%.12g'`` (CSV).

Python formats one float per call (about 1 us each on a busy machine); these format a whole block
at once. Each value is scaled by a power of ten in double-double arithmetic (about 1e-31 relative
error), which gives its correctly rounded decimal digits wherever the value is not within 1e-9 of
a rounding boundary. The shortest round-trip digits (``repr``) are the first of the 15-, 16- and
17-digit roundings that lie within half an ulp of the value (a shorter shortest form is the
15-digit one with its zeros stripped). Values near a boundary, exact powers of two (their ulp
interval is lopsided), values below 1e-280 or above 1e280, and non-finite values are
written by Python itself: the text is always Python's.
"""

from __future__ import annotations

import json
from functools import lru_cache

import numpy as np

_W = 24  # characters of the longest repr ('-1.2345678901234567e-308')
_LOW, _HIGH = 1e-280, 1e280  # outside: Python writes the value (the scalings would overflow)
_SPLIT = 134217729.0  # 2^27 + 1, Dekker's split
_AMBIGUOUS = 1e-9  # closer than this (in units of the last digit) to a boundary: Python decides


@lru_cache(maxsize=1)
def _powers() -> tuple[int, np.ndarray, np.ndarray]:
    """10^s as double-double (hi, lo) for s in -308..308: (offset, hi, lo)."""
    from fractions import Fraction

    lo_s, hi_s = -308, 308
    his, los = [], []
    for s in range(lo_s, hi_s + 1):
        exact = Fraction(10) ** s
        h = float(exact)
        his.append(h)
        los.append(float(exact - Fraction(h)))
    return -lo_s, np.array(his), np.array(los)


def _split(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    c = _SPLIT * a
    hi = c - (c - a)
    return hi, a - hi


def _scaled(x: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x * 10^s (x > 0) as an unnormalised double-double (ph, t), relative error about 1e-31."""
    off, H, L = _powers()
    ch, cl = H[s + off], L[s + off]
    ph = x * ch
    xh, xl = _split(x)
    hh, hl = _split(ch)
    pl = ((xh * hh - ph) + xh * hl + xl * hh) + xl * hl
    return ph, pl + x * cl


def _rounded(ph: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(D, frac): the nearest integer to ph + t (int64) and ph + t - D."""
    n1 = np.rint(ph)
    r = (ph - n1) + t
    n2 = np.rint(r)
    return n1.astype(np.int64) + n2.astype(np.int64), r - n2


def _exponent(x: np.ndarray, p: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """e10 = floor(log10 x) made exact, and x * 10^(p - 1 - e10) in [10^(p-1), 10^p) as (ph, t)."""
    # from the binary exponent (x in [2^(e-1), 2^e)): right or one too low; the next power of ten
    # (as a double) decides, and a value within an ulp of it is fixed below
    off, H, _ = _powers()
    e10 = np.floor((np.frexp(x)[1] - 1) * 0.30102999566398120).astype(np.int64)
    e10 += x >= H[e10 + 1 + off]
    ph, t = _scaled(x, p - 1 - e10)
    top, bottom = 10.0 ** p, 10.0 ** (p - 1)
    for _ in range(3):
        up = (ph > top) | ((ph == top) & (t >= 0))
        down = (ph < bottom) | ((ph == bottom) & (t < 0))
        if not (up.any() or down.any()):
            break
        e10 = e10 + up - down
        fix = up | down
        ph2, t2 = _scaled(x[fix], p - 1 - e10[fix])
        ph, t = ph.copy(), t.copy()
        ph[fix], t[fix] = ph2, t2
    return e10, ph, t


def _digits(x: np.ndarray, p: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Correctly rounded p-digit decimals of x > 0: (D int64 in [10^(p-1), 10^p), e10, ok)."""
    e10, ph, t = _exponent(x, p)
    D, frac = _rounded(ph, t)
    ok = np.abs(np.abs(frac) - 0.5) > _AMBIGUOUS
    over = 10 ** p <= D
    D = np.where(over, D // 10, D)
    return D, e10 + over, ok


def _shortest(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """repr's digits of x > 0 as a 17-digit integer (zeros appended), e10, ok.

    One scaling gives the 17-digit integer N and the remainder f (x * 10^s = N + f); the 16- and
    15-digit roundings follow from N's last digits, exactly."""
    e10, ph, t = _exponent(x, 17)
    N, f = _rounded(ph, t)
    off, H, _ = _powers()
    half = (0.5 * np.spacing(x)) * H[16 - e10 + off]  # half an ulp, in 17th-digit units
    # a power of two (its lower neighbour is nearer: lopsided) is left to Python
    ok = (np.frexp(x)[0] != 0.5) & (np.abs(np.abs(f) - 0.5) > _AMBIGUOUS)
    D = N
    X = e10
    chosen = np.zeros(x.shape, dtype=bool)
    for scale in (100, 10):  # 15 digits, then 16
        q = N // scale
        r = N - q * scale
        y = (r + f) / scale  # x * 10^(s - 17 + p) - q, in [-0.5 / scale, 1 - 0.5 / scale]
        up = np.rint(y)
        frac = y - up
        h = half / scale
        dist = np.abs(frac)
        ok &= (np.abs(dist - 0.5) > _AMBIGUOUS) & (np.abs(dist - h) > _AMBIGUOUS * h)
        take = ~chosen & (dist < h)
        Dp = (q + up.astype(np.int64)) * scale
        D = np.where(take, Dp, D)
        chosen |= take
    over = D >= 10 ** 17
    return np.where(over, D // 10, D), X + over, ok


_ASCII_0 = 48


@lru_cache(maxsize=4)
def _layouts(style: str, P: int) -> tuple[np.ndarray, list[list[tuple]], int]:
    """The layouts of a value's text: (dense lookup [negative, digits n, exponent column] -> layout,
    per layout its pieces, the exponent from which the text is scientific).

    A piece is ``(at, "lit", bytes)``, ``(at, "dig", a, b)`` (significant digits a..b-1) or
    ``(at, "exp", width)`` (the exponent's last ``width`` digits)."""
    limit = 16 if style == "repr" else P
    pieces: list[list[tuple]] = []
    dense = np.zeros((2, P + 1, limit + 8), dtype=np.int16)
    for neg in (0, 1):
        for n in range(1, P + 1):
            for X in range(-4, limit):
                text: list[tuple] = [("lit", b"-")] if neg else []
                if X >= 0:
                    text.append(("dig", 0, min(n, X + 1)))
                    if n < X + 1:
                        text.append(("lit", b"0" * (X + 1 - n)))
                    if n > X + 1:
                        text += [("lit", b"."), ("dig", X + 1, n)]
                    elif style == "repr":
                        text.append(("lit", b".0"))
                else:
                    text += [("lit", b"0." + b"0" * (-X - 1)), ("dig", 0, n)]
                dense[neg, n, X + 4] = len(pieces)
                pieces.append(_placed(text))
            for eneg in (0, 1):
                for ed in (2, 3):
                    text = [("lit", b"-")] if neg else []
                    text.append(("dig", 0, 1))
                    if n > 1:
                        text += [("lit", b"."), ("dig", 1, n)]
                    text += [("lit", b"e-" if eneg else b"e+"), ("exp", ed)]
                    dense[neg, n, limit + 4 + 2 * eneg + (ed - 2)] = len(pieces)
                    pieces.append(_placed(text))
    return dense, pieces, limit


def _placed(text: list[tuple]) -> list[tuple]:
    out, at = [], 0
    for piece in text:
        width = len(piece[1]) if piece[0] == "lit" else (piece[2] - piece[1] if piece[0] == "dig" else piece[1])
        out.append((at, *piece))
        at += width
    assert at <= _W
    return out


@lru_cache(maxsize=1)
def _chunk_tables() -> tuple[np.ndarray, np.ndarray]:
    """(10000,) uint32: the 4 ASCII digits of 0..9999 (zero-padded); (10000,) their trailing zeros."""
    text = "".join(f"{i:04d}" for i in range(10000)).encode()
    lut = np.frombuffer(text, dtype=np.uint32)
    tz = np.array([4 if i == 0 else len(f"{i:04d}") - len(f"{i:04d}".rstrip("0")) for i in range(10000)],
                  dtype=np.int64)
    return lut, tz


def _python(v: float, style: str) -> str:
    if style == "repr":
        return json.dumps(v)  # repr for finite values, NaN / Infinity as json writes them
    return format(v, ".12g")


def format_block(values: np.ndarray, style: str, seps: np.ndarray) -> bytes:
    """Text of ``values`` (M,) float64 formatted by ``style`` (``repr`` or ``g12``), each followed
    by its separator: ``seps`` (M,) uint64, up to 8 bytes (0 bytes are dropped)."""
    x = np.ascontiguousarray(values, dtype=float).ravel()
    M = x.size
    if M == 0:
        return b""
    P = 17 if style == "repr" else 12
    a = np.abs(x)
    normal = (a >= _LOW) & (a <= _HIGH)
    zero = a == 0
    work = np.where(normal, a, 1.0)
    if style == "repr":
        D, X, ok = _shortest(work)
    else:
        D, X, ok = _digits(work, P)
    ok = (ok & normal) | zero
    D[zero] = 0  # all digits '0', of which one is written
    X[zero] = 0
    # the digits as ASCII (4-digit chunks through a table), right-aligned in 24 bytes; their count
    lut, tzs = _chunk_tables()
    nc = -(-P // 4)
    first = 24 - 4 * nc + (4 * nc - P)  # byte of the first significant digit
    digits = np.zeros((M, 3), dtype=np.uint64)
    d32 = digits.view(np.uint32)
    rest = D
    trail = np.zeros(M, dtype=np.int64)
    done = zero.copy()
    for k in range(5, 5 - nc, -1):
        q = rest // 10000
        c = rest - q * 10000
        rest = q
        d32[:, k] = lut[c]
        trail = np.where(done, trail, trail + tzs[c])
        done |= c != 0
    n = P - trail
    n[zero] = 1
    dense, pieces, limit = _layouts(style, P)
    sci = (X < -4) | (limit <= X)
    ed = np.where(np.abs(X) >= 100, 3, 2)
    col = np.where(sci, limit + 4 + 2 * (X < 0) + (ed - 2), np.clip(X, -4, limit - 1) + 4)
    key = dense[np.signbit(x).astype(np.intp), n, col]
    # values sorted by layout: each layout is a few slice copies over its rows
    order = np.argsort(key, kind="stable")
    sk = key[order]
    row24 = np.dtype((np.void, 24))
    dig = digits.view(row24).ravel()[order].view(np.uint8).reshape(M, 24)
    out = np.zeros((M, _W + 8), dtype=np.uint8)
    Xs = np.abs(X[order])
    cuts = np.flatnonzero(sk[1:] != sk[:-1]) + 1
    for lo, hi in zip([0, *cuts.tolist()], [*cuts.tolist(), M], strict=True):
        o = out[lo:hi]
        for piece in pieces[int(sk[lo])]:
            at, kind = piece[0], piece[1]
            if kind == "lit":
                o[:, at:at + len(piece[2])] = np.frombuffer(piece[2], dtype=np.uint8)
            elif kind == "dig":
                o[:, at:at + piece[3] - piece[2]] = dig[lo:hi, first + piece[2]:first + piece[3]]
            else:
                e = Xs[lo:hi]
                for j in range(piece[2]):
                    o[:, at + piece[2] - 1 - j] = e % 10 + _ASCII_0
                    e = e // 10
    out.view(np.uint64)[:, _W // 8] = seps[order]
    # back to the values' order (32-byte rows)
    row32 = np.dtype((np.void, _W + 8))
    final = np.empty((M, _W + 8), dtype=np.uint8)
    final.view(row32).ravel()[order] = out.view(row32).ravel()
    for i in np.flatnonzero(~ok).tolist():
        text = _python(float(x[i]), style).encode()
        final[i, :_W] = 0
        final[i, : len(text)] = np.frombuffer(text, dtype=np.uint8)
    flat = final.ravel()
    return flat[flat != 0].tobytes()


def _seps(M: int, cols: int, inner: bytes, row_end: bytes, last: bytes) -> np.ndarray:
    """(M,) uint64: each value's separator (up to 8 bytes, 0 bytes dropped)."""

    def word(b: bytes) -> np.uint64:
        return np.frombuffer(b.ljust(8, b"\0"), dtype=np.uint64)[0]

    seps = np.full(M, word(inner), dtype=np.uint64)
    if cols:
        seps[cols - 1::cols] = word(row_end)
    if M:
        seps[-1] = word(last)
    return seps


def rows_text(table: np.ndarray, style: str, inner: bytes, row_end: bytes, last: bytes) -> bytes:
    """The values of ``table`` (R, C) row by row: ``inner`` after each value but a row's last,
    ``row_end`` after a row's last, ``last`` after the table's last value."""
    R, C = table.shape
    return format_block(table.ravel(), style, _seps(R * C, C, inner, row_end, last))
