"""The Python session of docs/python.md runs as written and prints what the page says it prints.
Skipped where matplotlib (and so numpy) is not installed, or the page is not at hand."""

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


def blocks(kind):
    with open(PAGE, encoding="utf-8") as f:
        return re.findall(r"```%s\n(.*?)```" % kind, f.read(), flags=re.S)


class Session(Case):
    def test_session_runs_and_prints_what_the_page_shows(self):
        if not os.path.exists(PAGE):
            self.skipTest("docs/python.md not at hand")
        if importlib.util.find_spec("matplotlib") is None:
            self.skipTest("matplotlib not installed")
        if not mrcrash.HAVE_NUMPY:
            self.skipTest("the session uses numpy arrays")
        code = [b for b in blocks("python") if "build_model" in b]
        self.assertEqual(len(code), 1, "one session on the page")
        printed = [b for b in blocks("text") if "occupant:" in b]
        self.assertEqual(len(printed), 1)
        tmp = tempfile.mkdtemp(prefix="mrcrash-doc-")
        self.addCleanup(shutil.rmtree, tmp, True)
        script = os.path.join(tmp, "session.py")
        with open(script, "w", encoding="utf-8") as f:
            f.write(code[0])
        env = dict(os.environ)
        env["MRCRASH_LIBRARY"] = mrcrash.library_path
        env["PYTHONPATH"] = os.path.dirname(os.path.dirname(os.path.abspath(mrcrash.__file__)))
        r = subprocess.run([sys.executable, script], cwd=tmp, env=env, capture_output=True,
                           text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.strip(), printed[0].strip())
        png = os.path.join(tmp, "occupant_deceleration.png")
        self.assertTrue(os.path.getsize(png) > 1000)


if __name__ == "__main__":
    unittest.main()
