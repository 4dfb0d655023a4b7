"""Text decoding of instrument exports: encoding detection, ``decode_bytes``, ``read_text``, encoding
hints.
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

from ..errors import DataQualityWarning, ReadError
from ._files import read_bytes


def decode_bytes(raw: bytes, path, encoding: str | None = None) -> tuple[str, str]:
    """Decode the bytes of a text export; return ``(text, encoding_used)``.

    Without ``encoding``: a BOM decides (UTF-8, UTF-16 LE/BE, UTF-32); UTF-16 without
    BOM is recognised from its NUL bytes; then strict UTF-8; then UTF-8 when only a
    few bytes at the end are broken (a :class:`~fricxr.DataQualityWarning` names
    them); then the one of CP949/EUC-KR, Shift-JIS (CP932), CP1252 and Latin-1 under which
    the text reads best (unit marks such as ``µm``, ``°C``, ``m²`` decode as such,
    no stray control or glued accented characters; see :func:`_score`): instrument
    software often writes ISO-8859-1 (the Dektak's µ byte 0xB5, a degree sign 0xB0),
    Korean and Japanese labs CP949 and Shift-JIS (μ as 0xA5EC and 0x83CA).
    """
    if encoding is not None and not isinstance(encoding, str):
        raise ReadError(f"{path}: encoding={encoding!r} is not an encoding name; use e.g. encoding='utf-8', "
                        "'utf-16', 'cp949', 'cp1252' or 'latin-1', or omit it to detect it.")
    if encoding is not None:
        try:
            text = raw.decode(encoding)
        except LookupError:
            raise ReadError(f"{path}: unknown encoding {encoding!r}; use e.g. encoding='utf-8', 'utf-16', "
                            "'cp949', 'cp1252' or 'latin-1'.") from None
        except UnicodeDecodeError as exc:
            raise ReadError(f"{path}: cannot be decoded as {encoding!r} ({exc}); pass another encoding= "
                            "(e.g. 'utf-8', 'utf-16', 'cp949', 'cp1252', 'latin-1') or omit it to detect it.") from None
        return text.lstrip("\ufeff"), encoding
    for bom, enc in ((b"\xef\xbb\xbf", "utf-8-sig"), (b"\xff\xfe\x00\x00", "utf-32"), (b"\x00\x00\xfe\xff", "utf-32"),
                     (b"\xff\xfe", "utf-16"), (b"\xfe\xff", "utf-16")):
        if raw.startswith(bom):
            try:
                return raw.decode(enc).lstrip("\ufeff"), enc.replace("-sig", "")
            except UnicodeDecodeError:
                return _broken_tail(raw, enc, path)
    head = raw[:4096]
    if len(head) >= 4 and head.count(b"\x00") >= len(head) // 4:
        even, odd = head[0::2].count(b"\x00"), head[1::2].count(b"\x00")
        enc = "utf-16-le" if odd > 3 * max(even, 1) else ("utf-16-be" if even > 3 * max(odd, 1) else None)
        if enc is None:
            raise ReadError(f"{path}: looks like a binary file, not a text export; check the file type.")
        try:
            return raw.decode(enc), enc
        except UnicodeDecodeError:
            return _broken_tail(raw, enc, path)
    if b"\x00" in head:
        raise ReadError(f"{path}: looks like a binary file, not a text export; check the file type.")
    try:
        return raw.decode("utf-8"), "utf-8"
    except UnicodeDecodeError as exc:
        tail = raw[exc.start:]
        # valid UTF-8 up to a few broken bytes at the very end (a cut character, padding) and no text after them;
        # a non-UTF-8 byte followed by text ('µm),y' in Latin-1) is another encoding
        if len(tail) <= 16 and exc.start >= 32 and not re.search(rb"[!-~]", tail):
            return _broken_tail(raw, "utf-8", path)
    return _best_single_byte_or_cjk(raw)


#: unit spellings whose characters tell a right decoding from a wrong one
_UNIT_MARKS = re.compile(r"[µμ㎛][mMsSlL]|[°º℃]\s?[CFK]?|[²³]|㎛|Å|[(\[][µμ]")
_CANDIDATES = ("cp949", "cp932", "cp1252", "latin-1")


def _best_single_byte_or_cjk(raw: bytes):
    """The decoding (CP949/EUC-KR, Shift-JIS/CP932, CP1252, Latin-1) under which the text reads best.

    Each candidate that decodes is scored: unit marks such as ``µm``, ``°C``, ``m²``
    and words of Hangul (KS X 1001) or Japanese count for it; C1 control characters,
    half-width katakana, rare Hangul syllables outside KS X 1001 and runs of accented
    letters (``¥ìm``, what CP949 ``μm`` looks like in Latin-1) count against it.  Ties
    go to the order above with Latin-1 before CP1252 unless bytes 0x80-0x9F occur.
    """
    sample = raw[:65536]
    scored = []
    for rank, enc in enumerate(_CANDIDATES):
        try:
            text = sample.decode(enc)
        except UnicodeDecodeError:
            if len(sample) < len(raw):     # the cut may split a two-byte character: retry without the tail
                try:
                    text = sample[:-1].decode(enc)
                except UnicodeDecodeError:
                    continue
            else:
                continue
        if enc == "latin-1" and not re.search(rb"[\x80-\x9f]", sample):
            rank = 1.5                      # plain ISO-8859-1 before CP1252 when nothing needs CP1252
        scored.append((_score(text, enc), -rank, enc))
    enc = max(scored)[2]
    try:
        return raw.decode(enc), enc
    except UnicodeDecodeError:
        return raw.decode("latin-1"), "latin-1"


def _score(text, enc):
    good = 3 * len(_UNIT_MARKS.findall(text))
    bad = 0
    for c in text:
        o = ord(c)
        if o < 128:
            continue
        if 0x80 <= o <= 0x9F or c == "\ufffd" or 0xFF61 <= o <= 0xFF9F:
            bad += 2
        elif 0xAC00 <= o <= 0xD7A3:
            code = c.encode("cp949", errors="replace")
            if len(code) == 2 and code[0] >= 0xB0 and code[1] >= 0xA1:
                good += 1
            else:
                bad += 2                    # a rare syllable: bytes of another encoding read as Korean
        elif 0x3040 <= o <= 0x30FF or 0x4E00 <= o <= 0x9FFF:
            good += 1 if enc in ("cp932", "cp949") else 0
    # accented letters glued together ('Ã©', '¥ì'): the bytes of a multi-byte character read one by one
    bad += 2 * len(re.findall(r"[\u00a0-\u00ff\u0152-\u02dc\u2013-\u2122]{2,}", text))
    return good - bad


def _broken_tail(raw, enc, path):
    text = raw.decode(enc, errors="replace")
    n = text.count("\ufffd")
    warnings.warn(f"{path}: {n} byte sequence(s) near the end are not valid {enc}; they were replaced by U+FFFD "
                  "(the file may be cut or padded); the text before them was read as " + enc + ".",
                  DataQualityWarning, stacklevel=4)
    return text.lstrip("\ufeff"), enc


def looks_binary(path: Path) -> bool:
    """True when :func:`decode_bytes` would call the file binary: NUL bytes that are no UTF-16/32 text, or a zip."""
    with open(path, "rb") as fh:
        head = fh.read(4096)
    if head.startswith((b"PK\x03\x04", b"\xef\xbb\xbf", b"\xff\xfe", b"\xfe\xff", b"\x00\x00\xfe\xff")):
        return head.startswith(b"PK\x03\x04")
    if len(head) >= 4 and head.count(b"\x00") >= len(head) // 4:
        even, odd = head[0::2].count(b"\x00"), head[1::2].count(b"\x00")
        return not (odd > 3 * max(even, 1) or even > 3 * max(odd, 1))
    return b"\x00" in head


#: bytes read to sniff whether a file is text before it is read whole
SNIFF_BYTES = 65536


def _refuse_binary_prefix(head: bytes, path) -> None:
    """ReadError for a prefix that is binary by the rule of :func:`decode_bytes` (NULs without a UTF-16/32 BOM)."""
    if head.startswith((b"\xef\xbb\xbf", b"\xff\xfe", b"\xfe\xff", b"\x00\x00\xfe\xff")):
        return
    sample = head[:4096]
    if len(sample) >= 4 and sample.count(b"\x00") >= len(sample) // 4:
        even, odd = sample[0::2].count(b"\x00"), sample[1::2].count(b"\x00")
        if odd > 3 * max(even, 1) or even > 3 * max(odd, 1):
            return     # UTF-16 without a BOM
        raise ReadError(f"{path}: looks like a binary file, not a text export; check the file type.")
    if b"\x00" in sample:
        raise ReadError(f"{path}: looks like a binary file, not a text export; check the file type.")


def read_text(path: Path, encoding: str | None = None) -> tuple[str, str]:
    """Read and decode a text file (see :func:`decode_bytes`); return ``(text, encoding_used)``.

    Line ends (CRLF, LF, CR, even CR CR LF) are normalised to LF, and the minus sign
    U+2212 (``−20``, as typeset exports and word processors write it) to ``-``.
    """
    if encoding is None:   # sniff a bounded prefix first: a binary file is refused without reading all of it
        _refuse_binary_prefix(read_bytes(path, SNIFF_BYTES), path)
    raw = read_bytes(path)
    text, used = decode_bytes(raw, path, encoding)
    text = text.lstrip("\ufeff").replace("\u2212", "-")
    if "\r" in text:
        text = re.sub(r"\r+\n", "\n", text).replace("\r", "\n")
    if not text.strip():
        raise ReadError(f"{path}: contains only white space; re-export the data.")
    return text, used


def encoding_hint(unit: str, used: str | None) -> str:
    """A hint at ``encoding=`` when a unit string looks garbled by a wrong decoding."""
    if unit is None:
        return ""
    odd = [c for c in str(unit) if ord(c) > 127 and c not in "µμ°º²³⁻¹·Å"]
    if not odd:
        return ""
    return (f" The text was decoded as {used or 'utf-8/latin-1'} and {unit!r} looks garbled: pass the file's "
            "encoding, e.g. encoding='cp949' (Korean), 'utf-16', 'cp1252' or 'utf-8'.")
