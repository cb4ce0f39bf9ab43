"""Benchmarks behind ``m2r bench``; each prints a table and can write Markdown."""
