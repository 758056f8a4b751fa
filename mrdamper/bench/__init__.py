"""Benchmarks and the evidence behind the engine's choices; nothing else imports this package."""
