"""The subcommands of ``mrdamper``, one module each.

Each module has an ``add(subparsers)`` that registers its parser, with
``func`` set to the function that runs it. These modules import only the
standard library and the project's light modules (options, numbers of the
thesis): the numerical libraries are imported when a command runs, so
``mrdamper --help`` answers at once.
"""
