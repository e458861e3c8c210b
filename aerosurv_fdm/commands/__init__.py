"""One module per `aerosurv` subcommand, each with `register(subparsers)`."""
