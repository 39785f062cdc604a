"""Defaults of the recordings that the node's parameters need without the writer's imports."""

#: default split of recordings: a new file every 5 minutes or 1 GB, whichever comes first.
#: At the node's default rate (~1.9 MB/s) 5 min is ~560 MB: a file small enough to copy,
#: open in Foxglove or lose to a crash, and few enough files per hour (12). The same
#: magnitudes ros2 bag users pass as --max-bag-duration / --max-bag-size (it has no
#: default split). Splitting also bounds the writer's memory: the MCAP chunk index
#: of a file is kept until the file is closed (see benchmarks/soak_memory.py).
DEFAULT_SPLIT_DURATION = 300.0  # s
DEFAULT_SPLIT_SIZE_BYTES = 1_000_000_000
