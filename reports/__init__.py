"""Figures and reports built from the reproduction's results."""
