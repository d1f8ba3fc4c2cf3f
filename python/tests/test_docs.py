"""The Python session of docs/python.md runs as written and prints what the page says it prints,
and the figures script still runs against the binding. Skipped where matplotlib (and so numpy) is
not installed, or the files are not at hand."""

import importlib.util
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import mrcrash

from support import REPO, Case

PAGE = os.path.join(REPO, "docs", "python.md")
FIGURES = os.path.join(REPO, "examples", "python", "figures.py")


def env_for_children():
    env = dict(os.environ)
    env["MRCRASH_LIBRARY"] = mrcrash.library_path
    env["PYTHONPATH"] = os.path.dirname(os.path.dirname(os.path.abspath(mrcrash.__file__)))
    return env


def need_plotting(case):
    if importlib.util.find_spec("matplotlib") is None:
        case.skipTest("matplotlib not installed")
    if not mrcrash.HAVE_NUMPY:
        case.skipTest("needs numpy arrays")


def blocks(kind):
    with open(PAGE, encoding="utf-8") as f:
        return re.findall(r"```%s\n(.*?)```" % kind, f.read(), flags=re.S)


class Snippets(Case):
    def test_every_short_example_runs(self):
        """Every other python block of the page runs as it stands (with the binding on the path)."""
        if not os.path.exists(PAGE):
            self.skipTest("docs/python.md not at hand")
        snippets = [b for b in blocks("python") if "occupant_deceleration" not in b]
        self.assertGreater(len(snippets), 0)
        for code in snippets:
            r = subprocess.run([sys.executable, "-c", "import mrcrash\n" + code], env=env_for_children(),
                               capture_output=True, text=True, timeout=120)
            self.assertEqual(r.returncode, 0, "%s\n%s" % (code, r.stderr))


class Session(Case):
    def test_session_runs_and_prints_what_the_page_shows(self):
        if not os.path.exists(PAGE):
            self.skipTest("docs/python.md not at hand")
        need_plotting(self)
        code = [b for b in blocks("python") if "occupant_deceleration" in b]
        self.assertEqual(len(code), 1, "one session on the page")
        printed = [b for b in blocks("text") if "occupant:" in b]
        self.assertEqual(len(printed), 1)
        tmp = tempfile.mkdtemp(prefix="mrcrash-doc-")
        self.addCleanup(shutil.rmtree, tmp, True)
        script = os.path.join(tmp, "session.py")
        with open(script, "w", encoding="utf-8") as f:
            f.write(code[0])
        r = subprocess.run([sys.executable, script], cwd=tmp, env=env_for_children(),
                           capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.strip(), printed[0].strip())
        png = os.path.join(tmp, "occupant_deceleration.png")
        self.assertGreater(os.path.getsize(png), 1000)



class FiguresScript(Case):
    def test_one_figure(self):
        if not os.path.exists(FIGURES):
            self.skipTest("examples/python/figures.py not at hand")
        need_plotting(self)
        tmp = tempfile.mkdtemp(prefix="mrcrash-fig-")
        self.addCleanup(shutil.rmtree, tmp, True)
        out = os.path.join(tmp, "new-folder")
        name = "fig04_mra_characterisation.png"
        r = subprocess.run([sys.executable, FIGURES, out, "--only", "fig04"],
                           env=env_for_children(), capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(os.listdir(out), [name])
        self.assertGreater(os.path.getsize(os.path.join(out, name)), 10000)
        r = subprocess.run([sys.executable, FIGURES, out, "--only", "fig99"],
                           env=env_for_children(), capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 2)
        self.assertIn("unknown figure", r.stderr)


if __name__ == "__main__":
    unittest.main()
