"""Little-endian CDR (XCDR1) code generated per message class, byte-equal to rosbags'.

Every primitive is aligned to its size relative to the byte after the 4-byte encapsulation
header. The generators track which offsets modulo 8 are possible at each field, so runs of
primitives (with their padding) become one ``struct`` call, chosen by the run's starting
phase when a string or sequence before it makes the phase known only at run time. Numeric
arrays and sequences go through their numpy buffers, sequences of messages whose fields are
all of one primitive type (Point, ColorRGBA, ...) through one ``struct`` call per sequence.
"""

from __future__ import annotations

import itertools
import struct
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy

from .classes import FieldSpec, numpy_dtype

CODES = {'bool': '?', 'byte': 'b', 'char': 'B', 'int8': 'b', 'uint8': 'B', 'int16': 'h',
         'uint16': 'H', 'int32': 'i', 'uint32': 'I', 'int64': 'q', 'uint64': 'Q',
         'float32': 'f', 'float64': 'd'}
SIZES = {name: struct.calcsize(code) for name, code in CODES.items()}
ALL_PHASES = frozenset(range(8))
HEADER = b'\x00\x01\x00\x00'
# zero bytes that bring an offset of phase p to a multiple of 8
PAD8 = tuple(b'\x00' * (-p & 7) for p in range(8))

Resolve = Callable[[str], type]


def _phases_after(phases: frozenset[int], align: int, step: int) -> frozenset[int]:
    """Phases after zero or more elements of ``step`` bytes, each aligned to ``align``."""
    found = set(phases)
    current = set(phases)
    for _ in range(8):
        current = {((p + (-p % align)) + step) % 8 for p in current}
        found |= current
    return frozenset(found)


@dataclass
class _Run:
    """Fixed-layout items (alignment, struct code, size, expression) read or written at once."""

    items: list[tuple[int, str, int, str | None]] = field(default_factory=list)

    def add(self, align: int, code: str, size: int, expr: str | None) -> None:
        self.items.append((align, code, size, expr))

    def layout(self, phase: int) -> tuple[str, int]:
        """The struct format (without byte order) starting at ``phase``, and the end phase."""
        fmt, offset = [], phase
        for align, code, size, _expr in self.items:
            pad = -offset % align
            if pad:
                fmt.append(f'{pad}x')
            fmt.append(code)
            offset += pad + size
        return ''.join(fmt), offset % 8

    def exprs(self) -> list[str]:
        return [expr for _a, _c, _s, expr in self.items if expr is not None]


def uniform_leaves(cls: type, resolve: Resolve, prefix: str = '') -> tuple[str, list[str]] | None:
    """(primitive, dotted field paths) when every leaf of ``cls`` is that one primitive."""
    base, paths = None, []
    for spec in cls._field_specs:
        if spec.kind == 'message':
            found = uniform_leaves(resolve(spec.base), resolve, f'{prefix}{spec.attr}.')
            if found is None:
                return None
            leaf, more = found
            paths += more
        elif spec.kind == 'scalar':
            leaf = spec.base
            paths.append(prefix + spec.attr)
        else:
            return None
        if base not in (None, leaf):
            return None
        base = leaf
    return (base, paths) if base is not None else None


class _Source:
    """Shared state of a generator: code lines, names for the generated code, phases."""

    def __init__(self, resolve: Resolve) -> None:
        self.resolve = resolve
        self.lines: list[str] = []
        self.env: dict[str, object] = {'numpy': numpy, 'struct': struct, 'PAD8': PAD8}
        self.indent = 1
        self.run = _Run()
        self.phases = frozenset({0})
        self._names = itertools.count()

    def name(self, prefix: str, value: object = None) -> str:
        """A fresh name; bound to ``value`` in the generated code's globals when given."""
        found = f'{prefix}{next(self._names)}'
        if value is not None:
            self.env[found] = value
        return found

    def emit(self, line: str) -> None:
        self.lines.append('    ' * self.indent + line)

    def structs(self) -> tuple[str | None, str | None, str | None, frozenset[int]]:
        """The pending run as (single Struct name | None, table name, end table name, ends)."""
        layouts = [self.run.layout(p) for p in range(8)]
        fmts = {layouts[p][0] for p in self.phases}
        ends = frozenset(layouts[p][1] for p in self.phases)
        if len(fmts) == 1:
            return self.name('_S', struct.Struct('<' + fmts.pop())), None, None, ends
        cache: dict[str, struct.Struct] = {}
        table = tuple(cache.setdefault(fmt, struct.Struct('<' + fmt)) for fmt, _ in layouts)
        return (None, self.name('_T', table),
                self.name('_E', tuple(end for _, end in layouts)), ends)

    def compile(self, head: str, type_name: str) -> Callable:
        """The function ``head`` (``def name(arg):``) with the emitted lines as its body."""
        source = head + '\n' + '\n'.join(self.lines) + '\n'
        exec(compile(source, f'<cdr {type_name}>', 'exec'), self.env)
        return self.env[head[4:head.index('(')]]


class SerializerSource(_Source):
    """Builds ``serialize(msg) -> bytes`` of one message class.

    ``pos`` holds, at run time, an offset congruent modulo 8 to the output's, less the
    ``delta`` bytes emitted since it was last set; it is only kept while the phase is not
    known statically.
    """

    def __init__(self, resolve: Resolve) -> None:
        super().__init__(resolve)
        self.delta = 0
        self.run.add(1, '4s', 0, '_HDR')  # the header: before offset 0, so size 0
        self.env['_HDR'] = HEADER
        self.parts = 0

    def phase(self) -> str:
        if len(self.phases) == 1:
            return str(next(iter(self.phases)))
        return f'(pos + {self.delta}) & 7' if self.delta else 'pos & 7'

    def sync(self) -> None:
        """Make ``pos`` hold the current phase (delta 0)."""
        if len(self.phases) == 1:
            self.emit(f'pos = {next(iter(self.phases))}')
        elif self.delta:
            self.emit(f'pos += {self.delta}')
        self.delta = 0

    def append(self, expr: str) -> None:
        self.emit(f'parts.append({expr})')
        self.parts += 1

    def flush(self) -> None:
        if not self.run.items:
            return
        single, table, ends_table, ends = self.structs()
        args = ', '.join(self.run.exprs())
        if single is not None:
            self.append(f'{single}.pack({args})')
            if len(ends) > 1:
                self.delta += self.env[single].size
        else:
            self.emit(f'ph = {self.phase()}')
            self.append(f'{table}[ph].pack({args})')
            if len(ends) > 1:
                self.emit(f'pos = {ends_table}[ph]')
            self.delta = 0
        self.phases = ends
        self.run = _Run()

    def chunk(self, expr: str, length: str, phases: frozenset[int]) -> None:
        """Bytes of a length known at run time; ``phases`` are the possible ones after it."""
        self.flush()
        self.append(expr)
        if len(self.phases) == 1:
            self.emit(f'pos = {next(iter(self.phases))} + {length}')
        else:
            self.emit(f'pos += {self.delta} + {length}' if self.delta else f'pos += {length}')
        self.delta = 0
        self.phases = phases

    def message(self, cls: type, expr: str) -> None:
        for spec in cls._field_specs:
            self.field(spec, f'{expr}.{spec.attr}')

    def string(self, expr: str) -> None:
        var = self.name('s')
        self.emit(f'{var} = {expr}.encode()')
        self.run.add(4, 'I', 4, f'len({var}) + 1')
        self.chunk(var, f'len({var})', ALL_PHASES)
        self.run.add(1, 'x', 1, None)  # the terminating NUL

    def field(self, spec: FieldSpec, expr: str) -> None:
        if spec.kind == 'scalar':
            self.run.add(SIZES[spec.base], CODES[spec.base], SIZES[spec.base], expr)
        elif spec.kind == 'string':
            self.string(expr)
        elif spec.kind == 'message':
            cls = self.resolve(spec.base)
            if len(cls._field_specs) > 1:
                var = self.name('m')
                self.emit(f'{var} = {expr}')
                expr = var
            self.message(cls, expr)
        elif spec.is_numeric and spec.kind == 'array':
            size = SIZES[spec.base]
            self.run.add(size, f'{spec.length * size}s', spec.length * size, f'{expr}.tobytes()')
        else:
            var = self.name('v')
            self.emit(f'{var} = {expr}')
            if spec.kind == 'sequence':
                self.run.add(4, 'I', 4, f'len({var})')
            else:
                self.emit(f'if len({var}) != {spec.length}:')
                self.emit(f"    raise ValueError('{spec.name} expects {spec.length} elements')")
            if spec.is_numeric:
                self.numeric_sequence(spec.base, var)
            elif spec.is_message and spec.kind == 'sequence' and \
                    uniform_leaves(self.resolve(spec.base), self.resolve):
                self.uniform_sequence(spec.base, var)
            else:
                self.loop(spec, var)

    def numeric_sequence(self, base: str, var: str) -> None:
        size = SIZES[base]
        self.flush()
        if size < 8:  # the count leaves the offset 4-aligned: no padding
            self.chunk(f'{var}.tobytes()', f'len({var}) * {size}',
                       _phases_after(self.phases, size, size))
            return
        self.sync()
        self.emit(f'if len({var}):')
        self.emit('    parts.append(PAD8[pos & 7])')
        self.emit(f'    parts.append({var}.tobytes())')
        self.emit('    pos = 0')
        self.parts += 2
        self.phases = self.phases | {0}

    def uniform_sequence(self, type_name: str, var: str) -> None:
        base, paths = uniform_leaves(self.resolve(type_name), self.resolve)
        code, size = CODES[base], SIZES[base]
        count = len(paths)
        item = self.name('it')
        leaves = ', '.join(f'{item}.{path}' for path in paths)
        # a list comprehension beats chain(map(attrgetter)) and array/numpy builders here
        values = (f'[x for {item} in {var} for x in ({leaves})]' if count > 1
                  else f'[{leaves} for {item} in {var}]')
        self.flush()
        self.sync()
        self.emit(f'if {var}:')
        if size == 8:  # after the count, elements of 8 bytes may need 4 bytes of padding
            self.emit('    pad = -pos & 7')
            self.emit(f"    parts.append(struct.pack('<%dx%d{code}' % (pad, {count} * len({var})),"
                      f' *{values}))')
            self.emit(f'    pos += pad + {count * size} * len({var})')
        else:
            self.emit(f"    parts.append(struct.pack('<%d{code}' % ({count} * len({var})),"
                      f' *{values}))')
            self.emit(f'    pos += {count * size} * len({var})')
        self.parts += 2
        self.phases = _phases_after(self.phases, size, count * size)

    def loop(self, spec: FieldSpec, var: str) -> None:
        self.flush()
        self.sync()
        item = self.name('it')
        self.emit(f'for {item} in {var}:')
        self.indent += 1
        self.phases = ALL_PHASES
        if spec.is_message:
            self.message(self.resolve(spec.base), item)
        else:
            self.string(item)
        self.flush()
        self.sync()
        self.indent -= 1
        self.phases = ALL_PHASES
        self.parts += 2

    def build(self, cls: type) -> Callable[[object], bytes]:
        self.message(cls, 'msg')
        if self.parts == 0:  # no field of run-time length: one pack call (phase 0: one Struct)
            single, *_ = self.structs()
            self.emit(f"return {single}.pack({', '.join(self.run.exprs())})")
        else:
            self.flush()
            self.lines.insert(0, '    parts = []')
            self.emit("return b''.join(parts)")
        return self.compile('def serialize(msg):', cls.__msgtype__)


class DeserializerSource(_Source):
    """Builds ``deserialize(data) -> msg`` of one message class.

    The read offset is ``pos + delta`` (``delta`` alone before the first field of a length
    known only at run time); offsets count from the start of ``data``, header included.
    """

    def __init__(self, resolve: Resolve) -> None:
        super().__init__(resolve)
        self.dynamic = False
        self.delta = 4
        self.deferred: list[str] = []
        self.env['_new'] = object.__new__

    def offset(self) -> str:
        if not self.dynamic:
            return str(self.delta)
        return f'pos + {self.delta}' if self.delta else 'pos'

    def sync(self) -> None:
        """Make ``pos`` the read offset (delta 0)."""
        if not self.dynamic:
            self.emit(f'pos = {self.delta}')
            self.dynamic = True
        elif self.delta:
            self.emit(f'pos += {self.delta}')
        self.delta = 0

    def flush(self) -> None:
        if self.run.items:
            single, table, _ends, ends = self.structs()
            targets = ''.join(f'{t}, ' for t in self.run.exprs())
            if single is not None:
                self.emit(f'{targets}= {single}.unpack_from(data, {self.offset()})')
                self.delta += self.env[single].size
            else:
                self.sync()
                self.emit(f'st = {table}[(pos + 4) & 7]')
                self.emit(f'{targets}= st.unpack_from(data, pos)')
                self.emit('pos += st.size')
            self.phases = ends
            self.run = _Run()
        for line in self.deferred:
            self.emit(line)
        self.deferred = []

    def value(self, base: str) -> str:
        var = self.name('t')
        self.run.add(SIZES[base], CODES[base], SIZES[base], var)
        return var

    def message(self, cls: type) -> str:
        """Reads the fields of ``cls``; returns the name the object will be bound to."""
        values = [(spec, self.field(spec)) for spec in cls._field_specs]
        var = self.name('o')
        self.deferred.append(f'{var} = _new({self.name("_C", cls)})')
        for spec, value in values:
            slot = '_' + spec.attr if spec.is_collection else spec.attr
            self.deferred.append(f'{var}.{slot} = {value}')
        return var

    def string(self) -> str:
        length = self.value('uint32')
        self.flush()
        self.sync()
        var = self.name('s')
        self.emit(f'end = pos + {length}')
        self.emit(f'if {length} < 1 or end > len(data) or data[end - 1]:')
        self.emit("    raise ValueError(f'invalid string at offset {pos}')")
        self.emit(f"{var} = str(data[pos:end - 1], 'utf-8')")
        self.emit('pos = end')
        self.phases = ALL_PHASES
        return var

    def field(self, spec: FieldSpec) -> str:
        if spec.kind == 'scalar':
            return self.value(spec.base)
        if spec.kind == 'string':
            return self.string()
        if spec.kind == 'message':
            return self.message(self.resolve(spec.base))
        if spec.is_numeric and spec.kind == 'array':
            size = SIZES[spec.base]
            raw = self.name('b')
            self.run.add(size, f'{spec.length * size}s', spec.length * size, raw)
            dtype = self.name('_D', numpy_dtype(spec.base))
            return f'numpy.frombuffer({raw}, {dtype}).copy()'
        count = self.value('uint32') if spec.kind == 'sequence' else str(spec.length)
        if spec.is_numeric:
            return self.numeric_sequence(spec.base, count)
        if spec.is_message and spec.kind == 'sequence' and \
                uniform_leaves(self.resolve(spec.base), self.resolve):
            return self.uniform_sequence(spec.base, count)
        return self.loop(spec, count)

    def numeric_sequence(self, base: str, count: str) -> str:
        size = SIZES[base]
        self.flush()
        self.sync()
        if size == 8:
            self.emit(f'if {count}:')
            self.emit('    pos += (4 - pos) & 7')
        var = self.name('a')
        dtype = self.name('_D', numpy_dtype(base))
        self.emit(f'{var} = numpy.frombuffer(data, {dtype}, {count}, pos).copy()')
        self.emit(f'pos += {count} * {size}')
        self.phases = _phases_after(self.phases, size, size)
        return var

    def uniform_sequence(self, type_name: str, count: str) -> str:
        cls = self.resolve(type_name)
        base, paths = uniform_leaves(cls, self.resolve)
        code, size = CODES[base], SIZES[base]
        maker = self.maker(cls, len(paths))
        self.flush()
        self.sync()
        if size == 8:
            self.emit(f'if {count}:')
            self.emit('    pos += (4 - pos) & 7')
        flat, var = self.name('f'), self.name('q')
        width = len(paths)
        self.emit(f"{flat} = struct.unpack_from('<%d{code}' % ({width} * {count}), data, pos)")
        columns = ', '.join(f'{flat}[{i}::{width}]' for i in range(width))
        self.emit(f'{var} = list(map({maker}, {columns}))')
        self.emit(f'pos += {count} * {width * size}')
        self.phases = _phases_after(self.phases, size, width * size)
        return var

    def maker(self, cls: type, width: int) -> str:
        """A generated function building one ``cls`` from its leaf values in order."""
        args = [f'a{i}' for i in range(width)]
        lines: list[str] = []
        leaves = iter(args)

        def build(kind: type) -> str:
            var = f'o{len(lines)}'
            lines.append(f'    {var} = _new({self.name("_C", kind)})')
            for spec in kind._field_specs:
                value = build(self.resolve(spec.base)) if spec.kind == 'message' \
                    else next(leaves)
                lines.append(f'    {var}.{spec.attr} = {value}')
            return var

        top = build(cls)
        name = self.name('_M')
        source = f"def {name}({', '.join(args)}):\n" + '\n'.join(lines) + f'\n    return {top}\n'
        exec(compile(source, f'<cdr {cls.__msgtype__}>', 'exec'), self.env)
        return name

    def loop(self, spec: FieldSpec, count: str) -> str:
        self.flush()
        self.sync()
        var = self.name('q')
        self.emit(f'if pos + {count} > len(data):')
        self.emit(f"    raise ValueError(f'invalid sequence length {{{count}}}')")
        self.emit(f'{var} = []')
        self.emit(f'for _ in range({count}):')
        self.indent += 1
        self.phases = ALL_PHASES
        item = self.message(self.resolve(spec.base)) if spec.is_message else self.string()
        self.flush()
        self.emit(f'{var}.append({item})')
        self.sync()
        self.indent -= 1
        self.phases = ALL_PHASES
        return var

    def build(self, cls: type) -> Callable[[object], object]:
        top = self.message(cls)
        self.flush()
        self.emit(f'if {self.offset()} + 3 < len(data):')
        self.emit("    raise ValueError('trailing bytes after the message')")
        self.emit(f'return {top}')
        return self.compile('def deserialize(data):', cls.__msgtype__)


class CdrCodecs:
    """Generated serializers and deserializers, built per class on first use."""

    def __init__(self, resolve: Resolve) -> None:
        self._resolve = resolve
        self.serializers: dict[type, Callable[[object], bytes]] = {}
        self.deserializers: dict[type, Callable[[object], object]] = {}

    def serializer(self, cls: type) -> Callable[[object], bytes]:
        """The serializer of ``cls`` (built and kept on first use)."""
        found = self.serializers[cls] = SerializerSource(self._resolve).build(cls)
        return found

    def deserializer(self, cls: type) -> Callable[[object], object]:
        """The deserializer of ``cls`` (built and kept on first use)."""
        found = self.deserializers[cls] = DeserializerSource(self._resolve).build(cls)
        return found
