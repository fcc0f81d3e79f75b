"""``ezdxf.readfile`` with a faster tag reader: the same document, a third less time.

ezdxf reads an ASCII DXF one line at a time (``readline``) and compiles the tags in a
generator; a third of ``readfile`` goes to that. Here the decoded text is split at once and
the tags are compiled in one loop with the same rules (point codes joined into vertices, ``0``
values stripped, types from ezdxf's table, ints written as floats accepted, comments skipped,
nothing after ``0 EOF``), then handed to ezdxf's own loader (``Drawing.from_tags``) for the
sections, tables, blocks and entities. Binary DXF, files that are not DXF and anything this
reader does not accept go to ``ezdxf.readfile`` itself, so errors and ``ezdxf.recover`` stay
as they were.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["FAST_MAX_BYTES", "compile_tags", "readfile"]

#: larger files are read by ezdxf line by line (this reader holds the text and its lines at once)
FAST_MAX_BYTES = 200_000_000


def readfile(path: str | Path) -> Any:
    """The ezdxf document of ``path`` (as ``ezdxf.readfile`` gives it)."""
    import ezdxf
    from ezdxf.document import Drawing
    from ezdxf.filemanagement import dxf_file_info
    from ezdxf.lldxf.validator import is_binary_dxf_file, is_dxf_file

    name = str(path)
    if is_binary_dxf_file(name) or not is_dxf_file(name) or Path(name).stat().st_size > FAST_MAX_BYTES:
        return ezdxf.readfile(name)
    info = dxf_file_info(name)
    with open(name, encoding=info.encoding, errors="surrogateescape") as fp:
        text = fp.read()
    try:
        tags = compile_tags(text)
        del text
        doc = Drawing.from_tags(iter(tags))
    except Exception:  # noqa: BLE001 - let ezdxf read it (and raise what it raises)
        return ezdxf.readfile(name)
    doc.filename = name
    return doc


def compile_tags(text: str) -> list[Any]:
    """The tags ``tag_compiler(ascii_tags_loader(stream))`` yields for ``text`` (newlines
    already universal, as a text-mode file gives them)."""
    from ezdxf.lldxf.const import DXFStructureError

    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()  # the newline that ends the last line
    pairs = len(lines) // 2  # a code without its value line ends the stream
    try:
        codes = list(map(int, lines[0 : 2 * pairs : 2]))
    except ValueError:
        raise DXFStructureError("invalid group code") from None
    values = lines[1 : 2 * pairs : 2]
    for i, (c, v) in enumerate(zip(codes, values, strict=True)):
        if c == 0 and v == "EOF":
            del codes[i + 1 :], values[i + 1 :]
            break
    if 999 in codes:
        kept = [i for i, c in enumerate(codes) if c != 999]
        codes = [codes[i] for i in kept]
        values = [values[i] for i in kept]
    return _compiled(codes, values)


def _compiled(codes: list[int], values: list[str]) -> list[Any]:
    from ezdxf.lldxf.const import DXFStructureError
    from ezdxf.lldxf.tagger import BINARY_DATA, POINT_CODES, TYPE_TABLE
    from ezdxf.lldxf.types import DXFBinaryTag, DXFTag, DXFVertex

    out: list[Any] = []
    append = out.append
    types = TYPE_TABLE
    n = len(codes)
    i = 0
    while i < n:
        code = codes[i]
        if code in POINT_CODES:
            if i + 1 >= n:
                break  # ezdxf stops without the point when the stream ends inside it
            if codes[i + 1] != code + 10:
                raise DXFStructureError("missing required y coordinate")
            if i + 2 >= n:
                break
            try:
                if codes[i + 2] == code + 20:
                    append(DXFVertex(code, (float(values[i]), float(values[i + 1]), float(values[i + 2]))))
                    i += 3
                else:
                    append(DXFVertex(code, (float(values[i]), float(values[i + 1]))))
                    i += 2
            except ValueError:
                raise DXFStructureError("invalid floating point values") from None
            continue
        value = values[i]
        i += 1
        if code in BINARY_DATA:
            try:
                append(DXFBinaryTag.from_string(code, value))
            except ValueError:
                raise DXFStructureError("invalid binary data") from None
            continue
        if code == 0:
            value = value.strip()
        kind = types.get(code, str)
        try:
            append(DXFTag(code, kind(value)))
        except ValueError:
            if kind is not int:
                raise DXFStructureError(f"invalid tag (code={code})") from None
            try:
                append(DXFTag(code, int(float(value))))
            except ValueError:
                raise DXFStructureError(f"invalid tag (code={code})") from None
    return out
