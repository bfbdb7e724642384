"""The one check of a directory that Run.open and Study.open take: it exists and holds the
file that makes it what it is, else FileNotFoundError with the CLI's words."""
from pathlib import Path


def existing_directory(directory, marker, kind, lacks):
    """Path(directory) if it is a directory holding MARKER; KIND names it in the message
    ("run", "sweep"), LACKS says what is missing."""
    d = Path(directory)
    if not d.is_dir():
        raise FileNotFoundError(f"'{directory}' is not a {kind} directory")
    if not (d / marker).is_file():
        raise FileNotFoundError(f"'{directory}' {lacks}")
    return d
