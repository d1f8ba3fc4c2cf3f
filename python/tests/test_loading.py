"""Finding and checking the shared library: the lookup order (MRCRASH_LIBRARY, next to the
package, the repository's build tree), the ImportError for a wrong path and for a library of
another ABI, __version__, and the MRCRASH_NO_NUMPY switch. Each case imports the package in a
fresh interpreter, so the environment of the case is the one the import sees."""

import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import mrcrash
from mrcrash import _lib

from support import Case, expected_numpy

PACKAGE = os.path.dirname(os.path.abspath(mrcrash.__file__))


def python(code, env_update, cwd=None, path=None):
    env = {k: v for k, v in os.environ.items() if k not in ("MRCRASH_LIBRARY", "PYTHONPATH")}
    env["MRCRASH_NO_NUMPY"] = "1"  # loading is the subject here; importing numpy only costs time
    env.update(env_update)
    if path is not None:
        env["PYTHONPATH"] = path
    return subprocess.run([sys.executable, "-c", code], env=env, cwd=cwd, capture_output=True,
                          text=True, timeout=120)


class Lookup(Case):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="mrcrash-py-")
        self.addCleanup(shutil.rmtree, self.tmp, True)

    def copy_package(self, root):
        dst = os.path.join(root, "mrcrash")
        shutil.copytree(PACKAGE, dst, ignore=shutil.ignore_patterns("__pycache__", "libmrcrash*"))
        return dst

    def test_environment_variable_first(self):
        r = python("import mrcrash; print(mrcrash.library_path)",
                   {"MRCRASH_LIBRARY": mrcrash.library_path}, path=os.path.dirname(PACKAGE))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.strip(), mrcrash.library_path)

    def test_wrong_environment_variable_is_a_clear_import_error(self):
        bad = os.path.join(self.tmp, "nothing-here.so")
        r = python("import mrcrash", {"MRCRASH_LIBRARY": bad}, path=os.path.dirname(PACKAGE))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("ImportError", r.stderr)
        self.assertIn(bad, r.stderr)
        self.assertIn("MRCRASH_LIBRARY", r.stderr)

    def test_next_to_the_package(self):
        pkg = self.copy_package(self.tmp)
        lib = os.path.join(pkg, _lib._library_file_names()[0])
        shutil.copy(os.path.realpath(mrcrash.library_path), lib)
        r = python("import mrcrash; print(mrcrash.library_path)", {}, path=self.tmp)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(os.path.realpath(r.stdout.strip()), os.path.realpath(lib))

    def test_build_tree_of_the_repository(self):
        # <repo>/python/mrcrash with the library at <repo>/build/libmrcrash.so.1
        repo = os.path.join(self.tmp, "repo")
        os.makedirs(os.path.join(repo, "python"))
        os.makedirs(os.path.join(repo, "build"))
        self.copy_package(os.path.join(repo, "python"))
        lib = os.path.join(repo, "build", _lib._library_file_names()[0])
        os.symlink(os.path.realpath(mrcrash.library_path), lib)
        r = python("import mrcrash; print(mrcrash.library_path)", {},
                   path=os.path.join(repo, "python"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.strip(), lib)

    def test_other_abi_is_refused(self):
        cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
        if cc is None:
            self.skipTest("no C compiler to build a library of another ABI")
        src = os.path.join(self.tmp, "fake.c")
        with open(src, "w") as f:
            f.write("int mrc_abi_version(void) { return 99; }\n")
        lib = os.path.join(self.tmp, "libfake.so")
        # the compiler runs without a sanitizer runtime the test run may preload
        env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
        subprocess.run([cc, "-shared", "-fPIC", "-o", lib, src], check=True, timeout=120, env=env)
        r = python("import mrcrash", {"MRCRASH_LIBRARY": lib}, path=os.path.dirname(PACKAGE))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("ImportError", r.stderr)
        self.assertIn("ABI version 99", r.stderr)

    def test_not_an_mrcrash_library_is_refused(self):
        libc = "libc.so.6" if sys.platform.startswith("linux") else None
        if libc is None:
            self.skipTest("needs a known non-mrcrash shared library")
        r = python("import mrcrash", {"MRCRASH_LIBRARY": libc}, path=os.path.dirname(PACKAGE))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("not an mrcrash library", r.stderr)


class Version(Case):
    def test_version_string(self):
        r = python("import mrcrash; print(mrcrash.__version__)",
                   {"MRCRASH_LIBRARY": mrcrash.library_path}, path=os.path.dirname(PACKAGE))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertRegex(r.stdout.strip(), r"^\d+\.\d+\.\d+$")
        self.assertEqual(r.stdout.strip(), mrcrash.__version__)


class InterpreterExit(Case):
    def test_handles_alive_at_exit_are_released_quietly(self):
        # Handles still referenced by module globals and by a reference cycle when the
        # interpreter shuts down: their __del__ runs during teardown and must say nothing.
        code = "\n".join([
            "import mrcrash",
            "m = mrcrash.MRA(voltage=1.0)",
            "net = mrcrash.build_model('1dof_integrated')",
            "res = net.run(t_end=0.01)",
            "ode = mrcrash.Ode(lambda t, y: [-y[0]], [1.0])",
            "ode.evolve(0.5)",
            "net.set_voltage_controller(net.mra, lambda t, x, v: 1.0)",
            "cycle = [mrcrash.MRA()]",
            "cycle.append(cycle)",
            "print('ok')",
        ])
        r = python(code, {"MRCRASH_LIBRARY": mrcrash.library_path}, path=os.path.dirname(PACKAGE))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.strip(), "ok")
        self.assertEqual(r.stderr, "")


class NumpySwitch(Case):
    def test_array_type_of_this_run(self):
        want = expected_numpy()
        if want is None:
            self.skipTest("the run does not state whether numpy must be used")
        self.assertEqual(mrcrash.HAVE_NUMPY, want)
        with mrcrash.build_model("1dof_base") as net, net.run(t_end=0.01) as res:
            t = res.time
        if want:
            import numpy
            self.assertIsInstance(t, numpy.ndarray)
        else:
            from array import array
            self.assertIsInstance(t, array)
            self.assertEqual(t.typecode, "d")

    def test_switch_turns_numpy_off(self):
        r = python("import mrcrash; print(mrcrash.HAVE_NUMPY)",
                   {"MRCRASH_LIBRARY": mrcrash.library_path, "MRCRASH_NO_NUMPY": "1"},
                   path=os.path.dirname(PACKAGE))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.strip(), "False")


if __name__ == "__main__":
    unittest.main()
