"""ctest entry for the Python tests of tests/ident: exits 77 (ctest SKIP) with
a message where pytest is missing; scipy's absence is a pytest skip."""
import os
import sys

try:
    import pytest
except ImportError:
    print("SKIPPED: pytest not installed for", sys.executable, "(Debian: python3-pytest)")
    sys.exit(77)

here = os.path.dirname(os.path.abspath(__file__))
sys.exit(pytest.main(["-q", "-rs", "-p", "no:cacheprovider", os.path.join(here, "test_scipy_crosscheck.py")]))
