"""What reproduce and sweep deliver: studies run and written out with the reports."""
