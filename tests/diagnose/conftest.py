import sys
from pathlib import Path

# The truth models live beside the tests (tests/diagnose/truth.py).
sys.path.insert(0, str(Path(__file__).parent))
