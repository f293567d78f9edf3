"""The command-line plumbing both render processes share (Blender's `strata_render.py` and
Mitsuba's `strata_mitsuba`): progress lines, one-line errors, argument types. Plain Python,
so either environment imports it."""

import argparse
import re
import sys


def progress(fraction, message):
    print("progress %.4f %s" % (max(0.0, min(1.0, fraction)), message), flush=True)


def fail(prefix, message):
    """One `<prefix>: error: <message>` line on stderr (whitespace folded), exit status 1."""
    sys.stdout.flush()
    print("%s: error: %s" % (prefix, " ".join(str(message).split())), file=sys.stderr, flush=True)
    sys.exit(1)


def parser(prefix, **kwargs):
    """An argument parser whose errors are one line through `fail`."""

    class OneLine(argparse.ArgumentParser):
        def error(self, message):
            fail(prefix, "bad arguments: %s" % message)

    return OneLine(**kwargs)


def resolution(text):
    m = re.fullmatch(r"(\d+)x(\d+)", text)
    if not m or int(m.group(1)) < 1 or int(m.group(2)) < 1:
        raise argparse.ArgumentTypeError("--resolution must be WxH with W, H >= 1, got %r" % text)
    return int(m.group(1)), int(m.group(2))
