"""The page's static files, served only from the package's ``viewer/static`` folder.

The table of servable files is built once from the package resources; a request is answered
only if its path names one of them *exactly*. There is no joining of request paths onto a
directory, so ``..``, encoded ``%2e%2e``, backslashes and absolute paths cannot reach anything
else: they simply are not in the table.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources

from ..errors import ConfigError

CONTENT_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".svg": "image/svg+xml",
    ".png": "image/png",
    ".ico": "image/x-icon",
}


@dataclass(frozen=True, slots=True)
class StaticFile:
    body: bytes
    content_type: str


def load_static() -> dict[str, StaticFile]:
    """URL path -> file, for every file of the package's ``viewer/static`` folder ('/': index.html)."""
    root = resources.files("sslcombo.viewer").joinpath("static")
    table: dict[str, StaticFile] = {}
    for entry in root.iterdir():
        name = entry.name
        suffix = name[name.rfind("."):] if "." in name else ""
        if entry.is_file() and suffix in CONTENT_TYPES:
            table[f"/static/{name}"] = StaticFile(entry.read_bytes(), CONTENT_TYPES[suffix])
    if "/static/index.html" not in table:
        raise ConfigError(f"the viewer's static/index.html is missing from the package (found {sorted(table)}); "
                          f"reinstall sslcombo")
    table["/"] = table["/static/index.html"]
    return table


def lookup(table: dict[str, StaticFile], request_path: str) -> StaticFile | None:
    """The file a request path names exactly (query string ignored), or None."""
    path = request_path.split("?", 1)[0].split("#", 1)[0]
    return table.get(path)
