"""A small reader for the FBX node tree (binary 6.x/7.x, both record sizes, and ASCII).

Why we read FBX ourselves at all when ufbx does: the `pyufbx` 0.0.7 binding hands out vertex
attribute *values* only (and reinterprets ufbx's double-precision values as float32), never
the per-corner index arrays, so UVs stored "IndexToDirect" cannot be mapped to corners from
it. We take the geometry from here and everything else (node transforms, materials,
textures, axes, units) from ufbx. Reading the tree first also bounds the work: every record
and array length is checked against the bytes present and the array sizes against the
memory budget before ufbx allocates anything.
"""

from __future__ import annotations

import re
import struct
import zlib
from dataclasses import dataclass, field

import numpy as np

from tessera.assets.validate import MeshBudget
from tessera.errors import TesseraError

BINARY_MAGIC = b"Kaydara FBX Binary  \x00"
MAX_DEPTH = 64
ARRAY_DTYPES = {ord("f"): np.dtype("<f4"), ord("d"): np.dtype("<f8"), ord("l"): np.dtype("<i8"),
                ord("i"): np.dtype("<i4"), ord("b"): np.dtype("u1"),
                ord("c"): np.dtype("u1")}
SCALAR_FORMATS = {ord("Y"): "<h", ord("C"): "<?", ord("I"): "<i", ord("F"): "<f", ord("D"): "<d", ord("L"): "<q"}


@dataclass
class FbxNode:
    name: str
    props: list = field(default_factory=list)
    children: list["FbxNode"] = field(default_factory=list)

    def child(self, name: str) -> "FbxNode | None":
        return next((c for c in self.children if c.name == name), None)

    def children_named(self, name: str) -> list["FbxNode"]:
        return [c for c in self.children if c.name == name]


@dataclass
class LazyArray:
    """A binary array property, decoded only when a geometry needs it."""

    dtype: np.dtype
    count: int
    encoding: int
    payload: bytes

    def decode(self, source: str) -> np.ndarray:
        size = self.count * self.dtype.itemsize
        if self.encoding == 0:
            raw = self.payload
        else:
            inflater = zlib.decompressobj()
            try:
                raw = inflater.decompress(self.payload, size + 1)
            except zlib.error as error:
                raise TesseraError(source, f"corrupt compressed FBX array ({error})") from None
        if len(raw) != size:
            raise TesseraError(source, f"FBX array declares {self.count} values but holds {len(raw)} bytes")
        return np.frombuffer(raw, self.dtype)


class FbxDocument:
    """The whole node tree, with the total declared array size kept within the budget."""

    def __init__(self, data: bytes, source: str, budget: MeshBudget):
        self.source, self.budget = source, budget
        self.array_bytes = 0
        self.ascii = not data.startswith(BINARY_MAGIC)
        if self.ascii:
            self.version, self.roots = _AsciiReader(data, self).read()
        else:
            self.version, self.roots = _BinaryReader(data, self).read()

    def fail(self, reason: str):
        raise TesseraError(self.source, reason)

    def count_array(self, count: int, itemsize: int) -> None:
        self.array_bytes += count * itemsize
        self.budget.check_bytes(self.source, self.array_bytes, "FBX arrays")

    def array(self, node: FbxNode | None, what: str) -> np.ndarray | None:
        """The numeric array held by `node` (binary array, ASCII `*N { a: ... }` or plain list)."""
        if node is None:
            return None
        props = node.props
        if len(props) == 1 and isinstance(props[0], LazyArray):
            return props[0].decode(self.source)
        if len(props) == 1 and isinstance(props[0], np.ndarray):
            return props[0]
        if len(props) == 1 and isinstance(props[0], str) and props[0].startswith("*"):
            values = node.child("a")
            return self.array(values, what) if values is not None else np.zeros(0)
        numbers = [p for p in props if isinstance(p, (int, float)) and not isinstance(p, bool)]
        if len(numbers) != len(props):
            self.fail(f"{what}: expected numbers")
        return np.asarray(numbers, np.float64)

    def walk(self):
        """Every node, depth-first (the tree is already depth-limited)."""
        stack = list(reversed(self.roots))
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(node.children))


class _BinaryReader:
    def __init__(self, data: bytes, document: FbxDocument):
        self.data, self.document = data, document

    def read(self) -> tuple[int, list[FbxNode]]:
        data = self.data
        if len(data) < 27:
            self.document.fail(f"FBX file too short ({len(data)} bytes)")
        version = struct.unpack_from("<I", data, 23)[0]
        if not 6000 <= version < 10000:
            self.document.fail(f"unsupported FBX version {version}")
        self.wide = version >= 7500
        roots, _ = self.node_list(27, len(data), 0, top_level=True)
        return version, roots

    def node_list(self, position: int, end: int, depth: int, top_level: bool = False):
        if depth > MAX_DEPTH:
            self.document.fail(f"FBX nodes nested deeper than {MAX_DEPTH}")
        nodes = []
        header = 25 if self.wide else 13
        while position + header <= end:
            if self.data[position:position + header] == bytes(header):
                return nodes, position + header
            node, position = self.node(position, end, depth)
            nodes.append(node)
        if top_level and nodes:
            return nodes, position  # some writers omit the final null record
        self.document.fail(f"FBX node list at byte {position} is not terminated")

    def node(self, position: int, end: int, depth: int):
        layout = "<QQQB" if self.wide else "<IIIB"
        header = struct.calcsize(layout)
        node_end, prop_count, prop_bytes, name_length = struct.unpack_from(layout, self.data, position)
        name_start = position + header
        props_start = name_start + name_length
        props_end = props_start + prop_bytes
        if not props_end <= node_end <= end or node_end <= position:
            self.document.fail(f"FBX record at byte {position} has a bad length")
        name = self.data[name_start:props_start].decode("utf-8", errors="replace")
        props = self.properties(props_start, props_end, prop_count)
        children = []
        if props_end < node_end:
            children, after = self.node_list(props_end, node_end, depth + 1)
            if after != node_end:
                self.document.fail(f"FBX record '{name}' at byte {position}: children do not fill it")
        return FbxNode(name, props, children), node_end

    def properties(self, position: int, end: int, count: int) -> list:
        if count > end - position:
            self.document.fail(f"FBX record at byte {position} claims {count} properties")
        props = []
        for _ in range(count):
            if position >= end:
                self.document.fail(f"FBX properties run past their record at byte {position}")
            code = self.data[position]
            position += 1
            if code in SCALAR_FORMATS:
                fmt = SCALAR_FORMATS[code]
                size = struct.calcsize(fmt)
                self.need(position, size, end)
                props.append(struct.unpack_from(fmt, self.data, position)[0])
                position += size
            elif code in ARRAY_DTYPES:
                value, position = self.array(position, end, ARRAY_DTYPES[code])
                props.append(value)
            elif code in (ord("S"), ord("R")):
                self.need(position, 4, end)
                length = struct.unpack_from("<I", self.data, position)[0]
                self.need(position + 4, length, end)
                raw = self.data[position + 4:position + 4 + length]
                props.append(raw.decode("utf-8", errors="replace") if code == ord("S") else raw)
                position += 4 + length
            else:
                self.document.fail(f"unknown FBX property type {code!r} at byte {position - 1}")
        if position != end:
            self.document.fail(f"FBX properties end at byte {position}, record says {end}")
        return props

    def array(self, position: int, end: int, dtype: np.dtype):
        self.need(position, 12, end)
        count, encoding, stored = struct.unpack_from("<III", self.data, position)
        position += 12
        self.need(position, stored, end)
        if encoding not in (0, 1):
            self.document.fail(f"unknown FBX array encoding {encoding} at byte {position - 12}")
        if encoding == 0 and stored != count * dtype.itemsize:
            self.document.fail(f"FBX array at byte {position - 12}: {count} values in {stored} bytes")
        self.document.count_array(count, dtype.itemsize)
        return LazyArray(dtype, count, encoding, self.data[position:position + stored]), position + stored

    def need(self, position: int, size: int, end: int) -> None:
        if position + size > end:
            self.document.fail(f"FBX data truncated at byte {position} (needs {size} more bytes)")


_TOKEN = re.compile(r"""
    (?P<space>[\s]+) | (?P<comment>;[^\n]*) |
    (?P<key>[A-Za-z_][\w|\-]*:) |
    (?P<string>"[^"]*") |
    (?P<number>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\w.#])) |
    (?P<punct>[{},]) |
    (?P<word>[^\s{},;":]+)
""", re.VERBOSE)


class _AsciiReader:
    """Tokens are keys (`Name:`), values separated by commas, and `{ ... }` child lists."""

    def __init__(self, data: bytes, document: FbxDocument):
        self.document = document
        if b"\x00" in data[:4096]:
            document.fail("not an FBX file (neither the binary magic nor ASCII text)")
        self.text = data.decode("utf-8", errors="replace")
        self.position = 0

    def read(self) -> tuple[int, list[FbxNode]]:
        roots = self.nodes(0)
        if self.token()[0] is not None:
            self.document.fail(f"unexpected '}}' at offset {self.position - 1}")
        header = next((n for n in roots if n.name == "FBXHeaderExtension"), None)
        version_node = header.child("FBXVersion") if header else None
        if version_node is None or not version_node.props or not isinstance(version_node.props[0], (int, float)):
            self.document.fail("not an FBX file (no FBXHeaderExtension/FBXVersion)")
        return int(version_node.props[0]), roots

    def token(self):
        """Next significant token as (kind, text), or (None, '') at the end."""
        while self.position < len(self.text):
            match = _TOKEN.match(self.text, self.position)
            if match is None:
                self.document.fail(f"unexpected character {self.text[self.position]!r} at offset {self.position}")
            self.position = match.end()
            kind = match.lastgroup
            if kind not in ("space", "comment"):
                return kind, match.group()
        return None, ""

    def peek(self):
        saved = self.position
        result = self.token()
        self.position = saved
        return result

    def nodes(self, depth: int) -> list[FbxNode]:
        if depth > MAX_DEPTH:
            self.document.fail(f"FBX nodes nested deeper than {MAX_DEPTH}")
        nodes = []
        while True:
            kind, text = self.peek()
            if kind is None or (kind == "punct" and text == "}"):
                return nodes
            if kind != "key":
                self.document.fail(f"expected a name at offset {self.position}, found {text[:20]!r}")
            self.token()
            nodes.append(self.node(text[:-1], depth))

    def node(self, name: str, depth: int) -> FbxNode:
        node = FbxNode(name, self.values())
        kind, text = self.peek()
        if kind == "punct" and text == "{":
            self.token()
            if self._array_body_follows():
                node.children = [FbxNode("a", [self.number_array()])]
            else:
                node.children = self.nodes(depth + 1)
            closing = self.token()
            if closing != ("punct", "}"):
                self.document.fail(f"'{name}': missing '}}' at offset {self.position}")
        return node

    def _array_body_follows(self) -> bool:
        kind, text = self.peek()
        return kind == "key" and text == "a:" and self._only_numbers_until_brace()

    def _only_numbers_until_brace(self) -> bool:
        end = self.text.find("}", self.position)
        body = self.text[self.position:end if end >= 0 else len(self.text)]
        return body.count(":") == 1

    def number_array(self) -> np.ndarray:
        """The `a: n, n, ...` body of an array node, parsed in one go (they can be huge)."""
        self.token()  # "a:"
        end = self.text.find("}", self.position)
        if end < 0:
            self.document.fail("FBX array is not closed with '}'")
        body = self.text[self.position:end]
        self.position = end
        fields = [f for f in body.replace("\n", " ").split(",")]
        if len(fields) == 1 and not fields[0].strip():
            return np.zeros(0)
        self.document.count_array(len(fields), 8)
        try:
            return np.array(fields, dtype=np.float64)
        except ValueError:
            self.document.fail("FBX array holds something that is not a number")

    def values(self) -> list:
        values, expect_value = [], True
        while True:
            kind, text = self.peek()
            if kind in (None, "key") or (kind == "punct" and text in "{}"):
                return values
            self.token()
            if kind == "punct":  # a comma; `Content: ,` starts with one
                expect_value = True
                continue
            if not expect_value:
                # A new line of a 6.x list without a comma: the value list has ended.
                self.position -= len(text)
                return values
            values.append(_ascii_value(kind, text))
            expect_value = False
            if len(values) > 100_000_000:
                self.document.fail("FBX value list too long")


def _ascii_value(kind: str, text: str):
    if kind == "string":
        return text[1:-1]
    if kind == "number":
        if re.fullmatch(r"[-+]?\d+", text):
            return int(text)
        return float(text)
    return text  # bare words such as T, Y, W or a '*24' array count
