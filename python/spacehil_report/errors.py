"""The one kind of error the user can fix: a bad input file or option (exit code 2)."""


class ReportError(Exception):
    """A problem with an input, printed as one line "<file>: <what is wrong>".

    Anything else that escapes is a bug in the report and is reported differently (exit 1),
    so the user can tell "my file is bad" from "the tool is broken".
    """

    def __init__(self, path, problem):
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}")
