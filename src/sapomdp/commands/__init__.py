"""One module per ``sapomdp`` subcommand.

Each module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``.
:mod:`sapomdp.cli` lists them in :data:`sapomdp.cli.COMMAND_MODULES` (module ``x_y`` defines
``x-y``) and imports only the one a command line names.
"""
