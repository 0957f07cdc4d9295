"""The self-contained HTML report (private modules)."""

from ._report import REPORT_STEPS as REPORT_STEPS
from ._report import build_report as build_report
