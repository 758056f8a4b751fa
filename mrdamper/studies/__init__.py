"""The studies: Chapter 4 scenarios, force tracking and tuning, identification, the quarter car and its ride metrics, sweeps over many runs."""
