"""One module per command group; each only parses arguments and calls plain functions."""
