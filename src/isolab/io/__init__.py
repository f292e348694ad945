"""Files: the project schema, load/save, JSON results; converts files to core objects."""

from .project import (
    EXAMPLES_DIR,
    Project,
    ProjectError,
    dumps_project,
    example_paths,
    load_project,
    loads_project,
    parse_project,
    save_project,
)
from .schema import FORMAT, ProjectModel

__all__ = [
    "EXAMPLES_DIR", "FORMAT", "Project", "ProjectError", "ProjectModel", "dumps_project",
    "example_paths", "load_project", "loads_project", "parse_project", "save_project",
]
