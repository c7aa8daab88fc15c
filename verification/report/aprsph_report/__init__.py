"""Report layer of aprsph: load runner output, recheck metrics, plot, and write report.md/report.html."""

REPORT_SCHEMA = "aprsph-report/1"
RESULT_SCHEMA = "aprsph-result/1"
SNAPSHOT_FORMAT = "aprsph-snapshot-1"
MARGINS_SCHEMA = "aprsph-margins/1"
