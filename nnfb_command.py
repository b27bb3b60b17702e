"""The ``nnfb`` command's entry point, outside the ``nnfbctl`` package on purpose: importing
``nnfbctl`` starts JAX (over a second), and Ctrl-C at any moment, that import included, must
end the command with one line and exit status 130, not a traceback."""

import sys


def main():
    try:
        from nnfbctl.cli import main as nnfb

        return nnfb()
    except KeyboardInterrupt:
        print("nnfb: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
