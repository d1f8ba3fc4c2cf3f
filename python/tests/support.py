"""Helpers shared by the binding's tests: where the public header and the C example programs are,
the array type the run is expected to produce, and a parser of the header's declarations, so
that the binding can be checked against the contract itself rather than against a copy of it."""

import os
import re
import unittest

import mrcrash

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
HEADER = os.environ.get("MRCRASH_HEADER") or os.path.join(REPO, "include", "mrcrash.h")


def header_text():
    """The public header with comments removed, or a skip if it is not at hand."""
    if not os.path.exists(HEADER):
        raise unittest.SkipTest("public header not found (set MRCRASH_HEADER)")
    with open(HEADER, encoding="utf-8") as f:
        raw = f.read()
    return re.sub(r"/\*.*?\*/", " ", raw, flags=re.S)


def header_functions():
    """{name: (return type, [parameter types])} of every MRC_API declaration, types normalised
    ("const double *", "mrc_mra **", ...), parameter names dropped."""
    src = header_text()
    # Preprocessor lines (the MRC_API definition itself among them) are not declarations.
    src = "\n".join(line for line in src.splitlines() if not line.lstrip().startswith("#"))
    out = {}
    for m in re.finditer(r"\bMRC_API\b([^;{]*?)\(([^;{]*?)\)\s*;", src, flags=re.S):
        head = " ".join(m.group(1).split())
        name = re.search(r"(\w+)\s*$", head).group(1)
        ret = norm_type(head[: head.rfind(name)])
        params = []
        for p in m.group(2).split(","):
            p = " ".join(p.split())
            if p in ("void", ""):
                continue
            pname = re.search(r"(\w+)\s*$", p).group(1)
            params.append(norm_type(p[: p.rfind(pname)]))
        out[name] = (ret, params)
    return out


def norm_type(t):
    t = " ".join(t.replace("*", " * ").split())
    return t.replace("* *", "**")


def header_enum_values(prefix):
    """{NAME: value} of every `MRC_<prefix>NAME = value` enumerator in the header."""
    src = header_text()
    return {m.group(1): int(m.group(2))
            for m in re.finditer(r"\bMRC_%s(\w+)\s*=\s*(-?\d+)" % prefix, src)}


def header_struct_fields(name):
    """Field names of `typedef struct <name> { ... }` in declaration order."""
    src = header_text()
    m = re.search(r"typedef\s+struct\s+%s\s*\{(.*?)\}\s*%s\s*;" % (name, name), src, flags=re.S)
    if not m:
        raise AssertionError("struct %s not in the header" % name)
    fields = []
    for decl in m.group(1).split(";"):
        decl = " ".join(decl.split())
        if not decl:
            continue
        # "double k2, c2" or "const mrc_mra *mra": the first declarator follows the type.
        parts = [p.strip() for p in decl.split(",")]
        first = re.search(r"(\w+)\s*$", parts[0]).group(1)
        fields.append(first)
        fields.extend(re.search(r"(\w+)\s*$", p).group(1) for p in parts[1:])
    return fields


def header_define(name):
    m = re.search(r"#define\s+%s\s+(\d+)" % name, header_text())
    return int(m.group(1))


def expected_numpy():
    """True/False if the test run states whether numpy must be in use, None if it does not."""
    flag = os.environ.get("MRCRASH_EXPECT_NUMPY")
    if flag is None or flag == "":
        return None
    return flag != "0"


def example_program(name):
    """Path of a built C example program given to the run (MRCRASH_<NAME>), or None."""
    path = os.environ.get("MRCRASH_" + name.upper())
    return path if path and os.path.exists(path) else None


def tolist(a):
    return [float(v) for v in a]


class Case(unittest.TestCase):
    """TestCase with a closeness assertion in the library tests' convention."""

    def assertClose(self, a, b, rtol=1e-12, atol=0.0, msg=None):
        a, b = float(a), float(b)
        if not (abs(a - b) <= atol + rtol * abs(b)):
            self.fail("%s%r != %r (rtol %g, atol %g, |diff| %g)"
                      % (msg + ": " if msg else "", a, b, rtol, atol, abs(a - b)))

    def assertAllClose(self, a, b, rtol=1e-12, atol=0.0, msg=None):
        a, b = tolist(a), tolist(b)
        self.assertEqual(len(a), len(b), msg)
        for i, (x, y) in enumerate(zip(a, b)):
            self.assertClose(x, y, rtol, atol, "%s[%d]" % (msg or "item", i))

    def assertStatus(self, ctx, status):
        """ctx: an assertRaises context of MrcrashError; checks code, name and message."""
        exc = ctx.exception
        self.assertEqual(exc.code, int(status))
        self.assertEqual(exc.name, "MRC_" + mrcrash.Status(status).name)
        self.assertTrue(exc.message)
