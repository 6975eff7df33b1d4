"""zmpkit.entry: the ``zmpkit`` console script ([project.scripts] in pyproject.toml).

It only imports zmpkit.runtime.cli and calls its ``main``, so that a Ctrl-C while the runtime is
being imported (numpy and the compiled binding: the command's first ~0.3 s, before ``main``'s
own handler exists) is one line and exit 130, as it is once ``main`` runs (issue 35, defect 9).
Its source sits in runtime/ (the runtime's console script) but it installs as its own package,
beside zmpkit.runtime, because importing anything inside zmpkit.runtime runs that package's
``__init__`` (numpy, the binding) first. It imports nothing but ``sys`` (already loaded by the interpreter) before that."""
import sys

INTERRUPTED = "zmpkit: interrupted; no output was written"  # what cli.main says on Ctrl-C before any output


def main():
    try:
        from zmpkit.runtime.cli import main as run
    except KeyboardInterrupt:
        print(INTERRUPTED, file=sys.stderr)
        return 130
    return run()


if __name__ == "__main__":
    sys.exit(main())
