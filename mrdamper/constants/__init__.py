"""The project's numbers and the one way for bad input to fail, at the bottom: every other package may import them, they import nothing of the project."""
