"""Exceptions that the command line turns into a one-line message and a non-zero exit status."""


class DemwarpError(Exception):
    """Base class: an error a user can act on; ``str()`` is the one-line message."""

    exit_code = 1


class ConfigError(DemwarpError):
    """Bad scene input. Holds every problem found, each as ``(location, message)``.

    ``location`` is ``"file:line: dotted.key"`` where the line is known. The first problem is the
    one-line message; ``problems`` keeps them all.
    """

    exit_code = 2

    def __init__(self, problems):
        if isinstance(problems, str):
            problems = [("", problems)]
        self.problems = list(problems)
        super().__init__(self.format_line(self.problems[0]))

    #: the longest line a problem prints [characters]
    LINE_LIMIT = 500

    @staticmethod
    def format_line(problem):
        location, message = problem
        line = f"{location}: {message}" if location else message
        return line if len(line) <= ConfigError.LINE_LIMIT else line[: ConfigError.LINE_LIMIT - 3] + "..."

    def lines(self):
        """Every problem, one line each."""
        return [self.format_line(p) for p in self.problems]


class InstabilityError(DemwarpError):
    """The run went numerically wrong (NaN, overlap beyond reason); the last good state was kept."""

    exit_code = 3


class CapacityError(DemwarpError):
    """A device buffer could not hold what the scene needs."""

    exit_code = 4


class OutputError(DemwarpError):
    """The output could not be written (a full disk, a file-size limit): the run stopped cleanly, its last complete
    checkpoint and the samples written before are kept."""

    exit_code = 5
