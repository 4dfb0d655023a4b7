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
    them); then Korean CP949/EUC-KR when the text decodes to Hangul; then CP1252 when
    it uses bytes 0x80-0x9F; else Latin-1 (instrument software often writes
    ISO-8859-1, e.g. the Dektak's µ byte 0xB5 or a degree sign 0xB0).
    """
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
        if len(raw) - exc.start <= 16 and exc.start >= 32:  # valid UTF-8 up to a few broken bytes at the end
            return _broken_tail(raw, "utf-8", path)
    korean = _try_korean(raw)
    if korean is not None:
        return korean, "cp949"
    if re.search(rb"[\x80-\x9f]", raw):
        try:
            return raw.decode("cp1252"), "cp1252"
        except UnicodeDecodeError:
            pass
    return raw.decode("latin-1"), "latin-1"


def _broken_tail(raw, enc, path):
    text = raw.decode(enc, errors="replace")
    n = text.count("\ufffd")
    warnings.warn(f"{path}: {n} byte sequence(s) near the end are not valid {enc}; they were replaced by U+FFFD "
                  "(the file may be cut or padded); the text before them was read as " + enc + ".",
                  DataQualityWarning, stacklevel=4)
    return text.lstrip("\ufeff"), enc


def _try_korean(raw: bytes):
    """CP949 text if the non-ASCII bytes decode mainly to Hangul (None otherwise)."""
    try:
        text = raw.decode("cp949")
    except UnicodeDecodeError:
        return None
    wide = [c for c in text if ord(c) > 127]
    if not wide:
        return None
    hangul = sum(1 for c in wide if "\uac00" <= c <= "\ud7a3" or "\u3131" <= c <= "\u318e")
    if hangul < 0.5 * len(wide):
        return None
    # most characters in the common KS X 1001 set: rules out Latin-1 such as 'µm' (0xB5 0x6D), which
    # CP949 would decode to a rare extension syllable
    ks = 0
    for c in wide:
        code = c.encode("cp949")
        ks += len(code) == 2 and code[0] >= 0xA1 and code[1] >= 0xA1
    return text if ks >= 0.5 * len(wide) else None


def read_text(path: Path, encoding: str | None = None) -> tuple[str, str]:
    """Read and decode a text file (see :func:`decode_bytes`); return ``(text, encoding_used)``.

    Line ends (CRLF, LF, CR, even CR CR LF) are normalised to LF.
    """
    raw = read_bytes(path)
    text, used = decode_bytes(raw, path, encoding)
    text = text.lstrip("\ufeff")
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
