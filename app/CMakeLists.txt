# The single executable build/bin/eyeloop and its subcommands.
