"""ctest entry for the Python tests of tests/ident: exits 77 (ctest SKIP) with
a message where pytest or scipy is missing (scipy's absence is a pytest skip
with its reason printed)."""
import os
import sys

try:
    import pytest
except ImportError:
    print("SKIPPED: pytest not installed for", sys.executable, "(Debian: python3-pytest)")
    sys.exit(77)

here = os.path.dirname(os.path.abspath(__file__))
rc = pytest.main(["-q", "-rs", "-p", "no:cacheprovider", os.path.join(here, "test_scipy_crosscheck.py")])
# Everything skipped (scipy missing: pytest's exit 5, "no tests collected"):
# a skip for ctest too, with pytest's message above.
sys.exit(77 if rc == pytest.ExitCode.NO_TESTS_COLLECTED else int(rc))
