"""The launch scripts' command-line convention: --help prints the usage on stdout and exits
0; a bad command line exits 2 with a message that names what was wrong."""
import argparse
import re
import sys


def parse_args(ap: argparse.ArgumentParser, argv=None) -> argparse.Namespace:
    """ap.parse_args(argv), but an unknown option is named first: argparse reports a
    missing positional argument before an unrecognized option, which hides a typo."""
    argv = sys.argv[1:] if argv is None else list(argv)
    for arg in argv:
        if arg == "--":
            break
        if _looks_like_option(arg) and not _is_known(ap, arg):
            ap.error(f"unrecognized option: {arg}")
    return ap.parse_args(argv)


def _looks_like_option(arg: str) -> bool:
    return arg.startswith("-") and arg != "-" and not re.match(r"^-\d", arg)


def _is_known(ap: argparse.ArgumentParser, arg: str) -> bool:
    name = arg.split("=", 1)[0]
    options = ap._option_string_actions  # every option string the parser accepts
    if name.startswith("--"):
        return any(o.startswith(name) for o in options)  # argparse takes unique prefixes
    return name[:2] in options  # a short option, its value perhaps attached (-k5)
