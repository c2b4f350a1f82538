"""reports: the operability scatter-diagram report, the campaign report and the go/no-go page."""
