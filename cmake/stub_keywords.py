"""Types the keyword constructors of the stubs: nanobind's stubgen writes the
``keyword_fields`` constructor (python/src/expose_common.hpp) as ``__init__(self, **kwargs)``;
this rewrites it, in each class, as keyword-only arguments named and typed like the class's
settable properties, so that editors and type checkers see ``Footstep(side: Side = ..., ...)``.

usage: python stub_keywords.py IN.pyi OUT.pyi   (run by CMakeLists.txt after nanobind_add_stub)
"""
import re
import sys

_CLASS = re.compile(r"^class (\w+)")
_GETTER = re.compile(r"^    def (\w+)\(self\) -> (.+?):(?: \.\.\.)?$")
_SETTER = re.compile(r"^    @(\w+)\.setter$")
_KW_INIT = "    def __init__(self, **kwargs) -> None:"


def typed(lines):
    # Pass 1: per class, its settable properties (name -> type) in definition order.
    fields, cls, pending = {}, None, False
    for i, line in enumerate(lines):
        m = _CLASS.match(line)
        if m:
            cls = m.group(1)
            fields[cls] = {}
            continue
        if cls is None:
            continue
        if line == "    @property":
            pending = True
            continue
        if pending:
            g = _GETTER.match(line)
            if g:
                fields[cls].setdefault(g.group(1), [g.group(2), False])
            pending = False
            continue
        s = _SETTER.match(line)
        if s and s.group(1) in fields[cls]:
            fields[cls][s.group(1)][1] = True
    # Pass 2: rewrite the keyword constructors.
    out, cls = [], None
    for line in lines:
        m = _CLASS.match(line)
        if m:
            cls = m.group(1)
        if line == _KW_INIT and cls in fields:
            args = [f"{name}: {t} = ..." for name, (t, settable) in fields[cls].items() if settable]
            line = f"    def __init__(self, *, {', '.join(args)}) -> None:" if args else line
        out.append(line)
    return out


def main(argv):
    src, dst = argv[1], argv[2]
    with open(src, encoding="utf-8") as f:
        lines = f.read().split("\n")
    with open(dst, "w", encoding="utf-8") as f:
        f.write("\n".join(typed(lines)))


if __name__ == "__main__":
    main(sys.argv)
