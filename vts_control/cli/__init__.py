"""The ``vts`` command: one argparse program with a subcommand per tool."""
