"""Tree execution: a tree.json bound to a backend and played as episodes.

- :mod:`.policy`: the py_trees tree, the leaf semantics and an episode's accounting;
- :mod:`.expr`: the interpreter of condition checks and action inputs (never ``eval``);
- :mod:`.params`: parameter values from defaults, params files and ``--set``;
- :mod:`.video`: episodes recorded offscreen.
"""
