"""Floats to text in numpy, byte for byte as Python writes them: ``repr`` (JSON) and ``'%.12g'`` (CSV).

Python formats one float per call (about 1 us each on a busy machine); these format a whole block
at once. Each value is scaled by a power of ten in double-double arithmetic (about 1e-31 relative
error), which gives its correctly rounded decimal digits wherever the value is not within 1e-9 of
a rounding boundary. The shortest round-trip digits (``repr``) are the first of the 15-, 16- and
17-digit roundings that lie within half an ulp of the value (a shorter shortest form is the
15-digit one with its zeros stripped). Values near a boundary, exact powers of two (their ulp
interval is lopsided), values below 1e-280 or above 1e280, non-finite values, and a block's few
scientific ones (fewer than SCIENTIFIC_SHARE) are written by Python itself: the text is always
Python's.

The text is assembled without a per-value layout step: every piece of a value's text (sign,
integer part, point, digits, exponent, separator) is written at a fixed place of its row, a mask
per layout (sign, digit count, exponent) keeps the bytes that belong to the value, and the 0
bytes between them are dropped.
"""

from __future__ import annotations

import json
from functools import lru_cache
from typing import NamedTuple

import numpy as np

_LOW, _HIGH = 1e-280, 1e280  # outside: Python writes the value (the scalings would overflow)
_SPLIT = 134217729.0  # 2^27 + 1, Dekker's split
_AMBIGUOUS = 1e-9  # closer than this (in units of the last digit) to a boundary: Python decides


class _Powers(NamedTuple):
    """10^s for s in -308..308, indexed by s + ``offset``: as a double-double (``hi`` + ``lo``),
    ``hi`` split in two halves of 26 bits (``hi_hi`` + ``hi_lo``, Dekker's split), and
    ``at_least``: the smallest double >= 10^s (x >= 10^s exactly iff x >= at_least)."""

    offset: int
    hi: np.ndarray
    lo: np.ndarray
    hi_hi: np.ndarray
    hi_lo: np.ndarray
    at_least: np.ndarray


@lru_cache(maxsize=1)
def _powers() -> _Powers:
    from fractions import Fraction

    lo_s, hi_s = -308, 308
    his, los = [], []
    for s in range(lo_s, hi_s + 1):
        exact = Fraction(10) ** s
        h = float(exact)
        his.append(h)
        los.append(float(exact - Fraction(h)))
    hi, lo = np.array(his), np.array(los)
    with np.errstate(over="ignore", invalid="ignore"):  # the split overflows above 1e300 (never scaled by)
        hh, hl = _split(hi)
    return _Powers(-lo_s, hi, lo, hh, hl, np.where(lo > 0, np.nextafter(hi, np.inf), hi))


_MANTISSA = (1 << 52) - 1


def _binary_exponent(x: np.ndarray) -> np.ndarray:
    """floor(log2 x) of normal x > 0, from its bits (what ``np.frexp(x)[1] - 1`` gives, cheaper)."""
    return (x.view(np.int64) >> 52) - 1023


def _split(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    c = _SPLIT * a
    hi = c - (c - a)
    return hi, a - hi


def _scaled(x: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x * 10^s (x > 0) as an unnormalised double-double (ph, t), relative error about 1e-31,
    and 10^s as a double."""
    pw = _powers()
    i = s + pw.offset
    ch = pw.hi.take(i)
    ph = x * ch
    xh, xl = _split(x)
    hh, hl = pw.hi_hi.take(i), pw.hi_lo.take(i)
    pl = ((xh * hh - ph) + xh * hl + xl * hh) + xl * hl
    return ph, pl + x * pw.lo.take(i), ch


def _rounded(ph: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(D, frac): the nearest integer to ph + t (int64) and ph + t - D."""
    n1 = np.rint(ph)
    r = (ph - n1) + t
    n2 = np.rint(r)
    return n1.astype(np.int64) + n2.astype(np.int64), r - n2


def _exponent(x: np.ndarray, p: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """e10 = floor(log10 x), and x * 10^(p - 1 - e10) in [10^(p-1), 10^p] as (ph, t), and the
    power of ten it was scaled by (as a double)."""
    # floor(log10 x) is floor(e * log10(2)) for x in [2^e, 2^(e+1)) (this product is exact to the
    # floor for every double's e) or one more: whether x >= 10^(that + 1), compared exactly
    pw = _powers()
    e10 = np.floor(_binary_exponent(x) * 0.30102999566398120).astype(np.int64)
    e10 += x >= pw.at_least.take(e10 + (1 + pw.offset))
    ph, t, scale = _scaled(x, p - 1 - e10)
    return e10, ph, t, scale


def _digits(x: np.ndarray, p: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Correctly rounded p-digit decimals of x > 0: (D int64 in [10^(p-1), 10^p), e10, ok)."""
    e10, ph, t, _ = _exponent(x, p)
    D, frac = _rounded(ph, t)
    ok = np.abs(np.abs(frac) - 0.5) > _AMBIGUOUS
    over = 10 ** p <= D
    if over.any():
        D = np.where(over, D // 10, D)
    return D, e10 + over, ok


def _shortest(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """repr's digits of x > 0 as a 17-digit integer (zeros appended), e10, ok.

    One scaling gives the 17-digit integer N and the remainder f (x * 10^s = N + f); the 16- and
    15-digit roundings follow from N's last two digits, exactly."""
    e10, ph, t, scale = _exponent(x, 17)
    N, f = _rounded(ph, t)
    bits = x.view(np.int64)
    half_ulp = (((bits >> 52) - 53) << 52).view(np.float64)  # 2^(e - 53) for x in [2^e, 2^(e+1))
    half = half_ulp * scale  # half an ulp, in units of the 17th digit
    # a power of two (its lower neighbour is nearer: lopsided) is left to Python
    ok = ((bits & _MANTISSA) != 0) & (np.abs(np.abs(f) - 0.5) > _AMBIGUOUS)
    r100 = (N - N // 100 * 100).astype(np.float64)
    r10 = r100 - 10.0 * np.floor(r100 * 0.1)  # exact for the integers 0..99
    delta = np.zeros(x.shape)
    for r, scale10 in ((r10, 10.0), (r100, 100.0)):  # 16 digits, then 15 (which wins)
        y = r + f  # x * 10^s - (N - r): in [-0.5, scale10 - 0.5]
        up = y > 0.5 * scale10
        dist = np.abs(y - scale10 * up)  # to the nearest multiple of scale10
        ok &= (np.abs(dist - 0.5 * scale10) > _AMBIGUOUS * scale10) & (np.abs(dist - half) > _AMBIGUOUS * half)
        take = dist < half
        delta += take * (scale10 * up - r - delta)
    D = N + delta.astype(np.int64)
    over = D >= 10 ** 17
    if over.any():
        D = np.where(over, D // 10, D)
    return D, e10 + over, ok


@lru_cache(maxsize=1)
def _chunk_tables() -> tuple[np.ndarray, np.ndarray]:
    """(10000,) uint32: the 4 ASCII digits of 0..9999 (zero-padded); (10000,) uint8 their trailing zeros."""
    text = "".join(f"{i:04d}" for i in range(10000)).encode()
    lut = np.frombuffer(text, dtype=np.uint32)
    tz = np.array([4 if i == 0 else len(f"{i:04d}") - len(f"{i:04d}".rstrip("0")) for i in range(10000)],
                  dtype=np.uint8)
    return lut, tz


class _Style(NamedTuple):
    """A text style: ``precision`` significant digits at most, scientific from 10^``limit`` (and
    below 1e-4), ``point_zero``: a whole number keeps ``.0`` (repr) or is written bare (%g)."""

    precision: int
    limit: int
    point_zero: bool
    longest: int  # characters of the longest text Python writes ('-1.2345678901234567e-308')

    @property
    def field(self) -> int:
        """Bytes of the digit field: the P digits zero-padded to 4-digit chunks (at least 3 zeros)."""
        return 4 * -(-(self.precision + 3) // 4)

    @property
    def columns(self) -> int:
        """Layout columns of the exponent: fixed -4..limit-1, then scientific (e-/e+, 2/3 digits)."""
        return self.limit + 8


STYLES = {"repr": _Style(17, 16, True, 24), "g12": _Style(12, 12, False, 19)}
SCIENTIFIC_SHARE = 1 / 256  # fewer of a block's values scientific: Python writes them (a narrower row)


def _python(v: float, style: str) -> str:
    if style == "repr":
        return json.dumps(v)  # repr for finite values, NaN / Infinity as json writes them
    return format(v, ".12g")


def _decimals(x: np.ndarray, style: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every value's significant digits as an integer of P digits, zeros appended (0 for a zero),
    the power of ten of its first digit, and whether both are certain (else Python writes it)."""
    a = np.abs(x)
    normal = (a >= _LOW) & (a <= _HIGH)
    zero = a == 0
    work = np.where(normal, a, 1.0)
    if style == "repr":
        D, X, ok = _shortest(work)
    else:
        D, X, ok = _digits(work, STYLES[style].precision)
    D[zero] = 0
    X[zero] = 0
    return D, X, (ok & normal) | zero


def _chunks(values: np.ndarray, words: np.ndarray) -> list[np.ndarray]:
    """Write ``values`` (M,) int64 < 10^(4 k) as 4k zero-padded ASCII digits into ``words`` (M, k)
    uint32; returns its 4-digit chunks, the most significant first."""
    lut, _ = _chunk_tables()
    k = words.shape[1]
    chunks = []
    rest = values
    for j in range(k - 1, -1, -1):
        if j:
            q = rest // 10000
            c = rest - q * 10000
            rest = q
        else:
            c = rest
        words[:, j] = lut.take(c)
        chunks.append(c)
    return chunks[::-1]


def _significant(chunks: list[np.ndarray], precision: int) -> np.ndarray:
    """The count of significant digits (trailing zeros stripped, at least 1) from the chunks."""
    _, tzs = _chunk_tables()
    tz = tzs.take(chunks[0])
    for c in chunks[1:]:
        tz = tzs.take(c) + (c == 0) * tz  # a zero chunk (4 zeros) adds to the zeros before it
    return np.maximum(precision - tz.astype(np.int64), 1)


class _Row(NamedTuple):
    """Where each piece of a value's text sits in its row of bytes: the sign, ``whole`` digits of
    the integer part (right-aligned), the point, the digit field, the exponent (``e+-`` and 4
    digits, when the block writes one), room for the longest text Python may write instead,
    then ``sep`` bytes of separator. A value's text is what its layout's mask keeps of the row."""

    style: str
    whole: int
    exponent: bool
    sep: int

    @property
    def point(self) -> int:
        return 1 + self.whole

    @property
    def digits(self) -> int:
        return 2 + self.whole

    @property
    def e(self) -> int:
        return self.digits + STYLES[self.style].field

    @property
    def separator(self) -> int:
        return max(self.e + (7 if self.exponent else 0), STYLES[self.style].longest)

    @property
    def width(self) -> int:
        return self.separator + self.sep


class _Exponents(NamedTuple):
    """Per decimal exponent X (indexed by X + ``offset``): its layout column (fixed -4..limit-1,
    then scientific e-/e+ with 2/3 digits), the digits of the integer part written, and the
    divisor that leaves them of the P-digit integer."""

    offset: int
    column: np.ndarray
    whole: np.ndarray
    divisor: np.ndarray


@lru_cache(maxsize=2)
def _exponents(style: _Style) -> _Exponents:
    offset = 400  # beyond any double's exponent
    X = np.arange(-offset, offset + 1)
    sci = (X < -4) | (style.limit <= X)
    column = np.where(sci, style.limit + 4 + 2 * (X < 0) + (np.abs(X) >= 100), np.clip(X, -4, style.limit - 1) + 4)
    ints = np.where(sci, 0, np.maximum(X, -1))  # the power of ten of the integer part's first digit
    divisor = 10 ** (style.precision - 1 - ints).astype(np.int64)
    return _Exponents(offset, column, np.maximum(ints, 0) + 1, divisor)


@lru_cache(maxsize=64)
def _masks(row: _Row) -> np.ndarray:
    """Per layout (sign, significant digits, exponent column) the bytes of a row its text keeps:
    (layouts,) rows of ``row.width`` bytes (0xff kept, 0 dropped), one void item each."""
    style = STYLES[row.style]
    P, C = style.precision, style.columns
    k = np.arange(2 * P * C)
    neg, n, col = k // (P * C), k // C % P + 1, k % C
    fixed = col < style.limit + 4
    X = np.where(fixed, col - 4, 0)  # scientific: the digits are written as for 10^0
    eneg, three = (col - style.limit - 4) // 2 == 1, (col - style.limit - 4) % 2 == 1
    whole = np.maximum(X, 0) + 1  # integer digits written ("0" below 1)
    point = (fixed & style.point_zero) | (n > np.where(fixed, X + 1, 1))
    pad = style.field - P
    lo = pad + 1 + X  # digit field kept: [lo, hi)
    hi = pad + np.where(fixed & style.point_zero, np.maximum(n, X + 2), n)
    j = np.arange(row.width)
    keep = np.zeros((k.size, row.width), dtype=bool)
    keep[:, 0] = neg == 1
    keep |= (j >= np.maximum(row.point - whole, 1)[:, None]) & (j < row.point)
    keep[:, row.point] = point
    keep |= (j >= row.digits + lo[:, None]) & (j < row.digits + hi[:, None])
    if row.exponent:
        sci = ~fixed
        keep[:, row.e] = sci
        keep[:, row.e + 1] = sci & ~eneg
        keep[:, row.e + 2] = sci & eneg
        keep |= sci[:, None] & (j >= row.e + 5 - three[:, None]) & (j < row.e + 7)
    keep[:, row.separator:row.separator + row.sep] = True
    masks = np.where(keep, np.uint8(0xFF), np.uint8(0))
    return masks.view(np.dtype((np.void, row.width))).ravel()


def format_block(values: np.ndarray, style: str, seps: np.ndarray) -> bytes:
    """Text of ``values`` (M,) float64 formatted by ``style`` (``repr`` or ``g12``), each followed
    by its separator: ``seps`` (M,) uint64, up to 8 bytes (0 bytes are dropped)."""
    x = np.ascontiguousarray(values, dtype=float).ravel()
    if x.size == 0:
        return b""
    st = STYLES[style]
    D, X, ok = _decimals(x, style)
    ex = _exponents(st)
    xi = X + ex.offset
    col = ex.column.take(xi)
    row, ok = _row(style, col, ex.whole.take(xi), seps, ok)
    text, n = _pieces(row, D, X, D // ex.divisor.take(xi), seps)
    keys = (np.signbit(x) * st.precision + (n - 1)) * st.columns + col  # the layout: an index into _masks
    text &= _masks(row).take(keys).view(np.uint8).reshape(x.size, -1)
    _python_writes(text, row, x, ok)
    return _compact(text)


def _row(style: str, column: np.ndarray, whole: np.ndarray, seps: np.ndarray,
         ok: np.ndarray) -> tuple[_Row, np.ndarray]:
    """The block's row: as many integer digits as its widest value, an exponent field when more
    than SCIENTIFIC_SHARE of its values are scientific (else those are Python's to write: ``ok``
    cleared), the separators' bytes."""
    sci = column >= STYLES[style].limit + 4
    scientific = int(np.count_nonzero(sci))
    sep_bytes = (int(np.bitwise_or.reduce(seps)).bit_length() + 7) // 8
    row = _Row(style, int(whole.max()), scientific > SCIENTIFIC_SHARE * column.size, sep_bytes)
    if scientific and not row.exponent:
        ok = ok & ~sci
    return row, ok


def _pieces(row: _Row, D: np.ndarray, X: np.ndarray, whole: np.ndarray,
            seps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every piece of every value's text at its place in the row (M, row.width) uint8, before
    the masks, and the values' significant digit counts."""
    M = D.size
    text = np.empty((M, row.width), dtype=np.uint8)
    text[:, 0] = ord("-")
    text[:, row.point] = ord(".")
    if row.whole == 1:
        text[:, 1] = whole.astype(np.uint8) + np.uint8(48)
    else:
        words = np.empty((M, -(-row.whole // 4)), dtype=np.uint32)
        _chunks(whole, words)
        text[:, 1:row.point] = words.view(np.uint8)[:, words.shape[1] * 4 - row.whole:]
    n = _significant(_chunks(D, text[:, row.digits:row.e].view(np.uint32)), STYLES[row.style].precision)
    if row.exponent:
        text[:, row.e:row.e + 3] = np.frombuffer(b"e+-", dtype=np.uint8)
        _chunks(np.minimum(np.abs(X), 9999), text[:, row.e + 3:row.e + 7].view(np.uint32))
    sep_text = np.ascontiguousarray(seps, dtype=np.uint64).view(np.uint8).reshape(M, 8)
    text[:, row.separator:] = sep_text[:, :row.sep]
    return text, n


def _python_writes(text: np.ndarray, row: _Row, x: np.ndarray, ok: np.ndarray) -> None:
    """Python's own text for the values not ``ok``, in their rows (the separator stays)."""
    for i in np.flatnonzero(~ok).tolist():
        python = _python(float(x[i]), row.style).encode()
        assert len(python) <= row.separator
        text[i, :row.separator] = 0
        text[i, :len(python)] = np.frombuffer(python, dtype=np.uint8)


def _compact(text: np.ndarray) -> bytes:
    """The rows' bytes without their 0 bytes."""
    return text.tobytes().translate(None, b"\0")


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
