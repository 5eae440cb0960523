"""Typed errors that name the file, the scene and the field at fault."""

from __future__ import annotations


class SurroundAugError(Exception):
    """Base class of every error raised by surround-aug."""


class SceneValidationError(SurroundAugError, ValueError):
    """A scene (or a part of it) breaks an invariant of the scene format.

    The message always starts with ``scene '<id>', field '<field>':`` so that a
    bad item is found without a debugger, even from inside a DataLoader worker.
    """

    def __init__(self, scene_id: str, field: str, message: str, file: str | None = None) -> None:
        self.scene_id = scene_id
        self.field = field
        self.file = file
        self.message = message
        where = f"file '{file}', " if file else ""
        super().__init__(f"{where}scene '{scene_id}', field '{field}': {message}")


class DataFormatError(SurroundAugError, ValueError):
    """A raw file is malformed: names the file and the element that is wrong."""

    def __init__(self, file: str, element: str, message: str) -> None:
        self.file = file
        self.element = element
        super().__init__(f"file '{file}', element '{element}': {message}")
