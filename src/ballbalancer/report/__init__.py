"""The self-contained HTML report (private modules)."""

from ._report import REPORT_SECTIONS as REPORT_SECTIONS
from ._report import REPORT_STEPS as REPORT_STEPS
from ._report import ReportOptions as ReportOptions
from ._report import build_report as build_report
from ._report import run_up_transient as run_up_transient
