"""Reproduction of Sanusi's thesis "Modeling and Force Tracking Control of
Bouc-Wen MR Damper Model" as python-control block diagrams."""

__version__ = "0.1.0"
