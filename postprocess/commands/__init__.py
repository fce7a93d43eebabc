"""The subcommands of ``heapdip-post``, one module each (issue 44): each has ``add(sub)``, its
parser (which sets ``func`` to its ``run``), and ``run(args)``, the work. COMMANDS is their order
in the help."""
COMMANDS = ('profile', 'plot', 'vtk', 'stress', 'compare', 'study', 'liggghts', 'contrast', 'check', 'synthetic')
