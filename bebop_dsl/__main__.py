"""``python -m bebop_dsl`` runs the ``bebop`` command line."""
from bebop_dsl.cli import main

main()
