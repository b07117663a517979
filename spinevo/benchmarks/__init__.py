"""Benchmarks run by ``spinevo bench NAME``: each module has ``main(quick=False)`` and prints ratios against a baseline measured in the same process."""
