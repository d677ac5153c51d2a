#!/usr/bin/env python3
"""Runs a command and prints its exit status and peak resident memory in kB (the
kernel's ru_maxrss of the child, as /usr/bin/time -v reports it), with no package
beyond Python. stdout and stderr of the command go to the two files given.

  maxrss.py STDOUT STDERR COMMAND [ARG...]    prints "RC MAXRSS_KB"
"""
import resource
import subprocess
import sys


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    with open(sys.argv[1], "wb") as out, open(sys.argv[2], "wb") as err:
        rc = subprocess.call(sys.argv[3:], stdout=out, stderr=err)
    print(rc, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
    return 0


if __name__ == "__main__":
    sys.exit(main())
