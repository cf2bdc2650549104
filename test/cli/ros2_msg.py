"""ros2_msg.py: the DDS types of a ROS 2 interface package, derived from its .msg files by the
rosidl mapping, independently of the IDL that the C tools are built from.

What rosidl does for a message PKG/msg/Name.msg on a DDS middleware (rosidl_adapter, then
rosidl_generator_dds_idl; the ROS 2 design article "Interface definition using .msg / .srv /
.action files"):
  - the DDS type is PKG::msg::dds_::Name_ (type name on the wire "PKG::msg::dds_::Name_"), no
    key, no extensibility annotation (final), fields in .msg order with the .msg names;
  - primitive types: bool -> boolean, byte -> octet, char -> uint8, int8/uint8 -> int8/uint8,
    int16 -> short, uint16 -> unsigned short, int32 -> long, uint32 -> unsigned long,
    int64 -> long long, uint64 -> unsigned long long, float32 -> float, float64 -> double,
    string -> string, string<=N -> string<N>;
  - T[N] is an array of N, T[] an unbounded sequence<T>, T[<=N] a bounded sequence<T, N>;
  - constants "T NAME=VALUE" go into a module Name_Constants inside dds_ (they are not fields).
Only what this project's messages can use is accepted (no nested message types, no defaults);
anything else is refused with file:line.

Used by test/cli/test_ros2.py: the field list is compared with the committed IDL and with the type
that arrest-replay --ros2 announces on the wire (cyclonedds typeof), and Python types for the
cyclonedds binding are built from it.
"""

import re

IDL = {
    'bool': 'boolean', 'byte': 'octet', 'char': 'uint8', 'int8': 'int8', 'uint8': 'uint8',
    'int16': 'short', 'uint16': 'unsigned short', 'int32': 'long', 'uint32': 'unsigned long',
    'int64': 'long long', 'uint64': 'unsigned long long', 'float32': 'float',
    'float64': 'double', 'string': 'string',
}

FIELD_RE = re.compile(r'^([a-z][a-z0-9]*)(<=\d+)?(\[(<=)?(\d*)\])?\s+([a-z][a-z0-9_]*)\s*$')
CONST_RE = re.compile(r'^([a-z][a-z0-9]*)\s+([A-Z][A-Z0-9_]*)\s*=\s*(\S+)\s*$')
NAME_OK = re.compile(r'^(?!.*__)(?!.*_$)[a-z][a-z0-9_]*$')


class MsgError(Exception):
    """A .msg file outside what this mapping accepts: str() is 'file:line: what'."""


def parse_msg(path):
    """Return (constants, fields): constants [(idl_type, NAME, value)], fields
    [(name, idl_base_type, kind, bound)] with kind 'scalar', 'array', 'sequence' or
    'bounded_sequence' and bound the array size or upper bound (None otherwise)."""
    constants, fields, names = [], [], set()
    with open(path, encoding='utf-8') as f:
        for no, raw in enumerate(f, 1):
            line = raw.split('#', 1)[0].strip()
            if not line:
                continue
            where = '%s:%d' % (path, no)
            m = CONST_RE.match(line)
            if m:
                t, name, value = m.groups()
                if t not in IDL or t == 'string':
                    raise MsgError('%s: constant type %s not supported' % (where, t))
                constants.append((IDL[t], name, value))
                continue
            m = FIELD_RE.match(line)
            if not m:
                raise MsgError('%s: not a field or constant: %r' % (where, line))
            t, strbound, arr, le, size, name = m.groups()
            if t not in IDL:
                raise MsgError('%s: type %s is not a primitive type' % (where, t))
            if not NAME_OK.match(name) or name in names:
                raise MsgError('%s: field name %r invalid or repeated' % (where, name))
            names.add(name)
            base = IDL[t]
            if strbound:
                if t != 'string':
                    raise MsgError('%s: only strings take <=N' % where)
                base = 'string<%s>' % strbound[2:]
            if arr is None:
                fields.append((name, base, 'scalar', None))
            elif size == '':
                if le:
                    raise MsgError('%s: [<=] without a bound' % where)
                fields.append((name, base, 'sequence', None))
            elif le:
                fields.append((name, base, 'bounded_sequence', int(size)))
            else:
                fields.append((name, base, 'array', int(size)))
    return constants, fields


def dds_type_name(pkg, msg):
    """The DDS type name of PKG/msg/MSG."""
    return '%s::msg::dds_::%s_' % (pkg, msg)


def dds_idl(pkg, msgs):
    """IDL text of the dds_ module, as rosidl_generator_dds_idl writes it (one file per message
    there; here all in one, in the order given). msgs: [(name, constants, fields)]."""
    out = ['module %s {' % pkg, 'module msg {', 'module dds_ {']
    for name, constants, fields in msgs:
        if constants:
            out.append('module %s_Constants {' % name)
            out += ['const %s %s = %s;' % c for c in constants]
            out.append('};')
        out.append('struct %s_ {' % name)
        for fname, base, kind, bound in fields:
            if kind == 'scalar':
                out.append('%s %s;' % (base, fname))
            elif kind == 'array':
                out.append('%s %s[%d];' % (base, fname, bound))
            elif kind == 'sequence':
                out.append('sequence<%s> %s;' % (base, fname))
            else:
                out.append('sequence<%s, %d> %s;' % (base, bound, fname))
        out.append('};')
    out += ['};', '};', '};']
    return '\n'.join(out) + '\n'


def idl_tokens(text):
    """Tokens of an IDL text without comments and preprocessor lines, for comparisons that
    ignore layout and comments."""
    text = re.sub(r'/\*.*?\*/', ' ', text, flags=re.S)
    text = re.sub(r'//[^\n]*', ' ', text)
    text = re.sub(r'^\s*#[^\n]*', ' ', text, flags=re.M)
    return re.findall(r'[A-Za-z_][A-Za-z0-9_]*|\d+|::|[{}\[\]<>;,=]', text)


def python_type(pkg, msg, fields):
    """A cyclonedds.idl struct class for PKG::msg::dds_::MSG_ built from the fields (final, no
    key), for the binding's readers."""
    from cyclonedds.idl import make_idl_struct
    from cyclonedds.idl import types as t
    scalar = {
        'boolean': bool, 'octet': t.uint8, 'uint8': t.uint8, 'int8': t.int8,
        'short': t.int16, 'unsigned short': t.uint16, 'long': t.int32,
        'unsigned long': t.uint32, 'long long': t.int64, 'unsigned long long': t.uint64,
        'float': t.float32, 'double': t.float64, 'string': str,
    }
    ann = {}
    for name, base, kind, bound in fields:
        b = scalar[base]
        if kind == 'scalar':
            ann[name] = b
        elif kind == 'array':
            ann[name] = t.array[b, bound]
        elif kind == 'sequence':
            ann[name] = t.sequence[b]
        else:
            ann[name] = t.sequence[b, bound]
    return make_idl_struct(msg + '_', dds_type_name(pkg, msg), ann)
