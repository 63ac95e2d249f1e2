"""Entry point: `python3 -m spacehil_report` (see report.py)."""
import sys

from .report import main

sys.exit(main())
