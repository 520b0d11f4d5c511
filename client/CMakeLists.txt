# client/: graspctl, the command-line tool (offline subcommands now, server ones later).
