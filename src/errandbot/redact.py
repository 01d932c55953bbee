"""One function that hides secrets in text meant for people: passwords in URLs, keys in queries.

``redacted("postgresql://bot:hunter2@db/errandbot")`` is ``"postgresql://bot:***@db/errandbot"``;
``?api_key=…``, ``&token=…`` and the like keep their name and lose their value. Decision: mask
where text leaves for a person (the command line's error line, ``config show``, the server's
error answers), so a new error message that names a URL cannot leak by forgetting to mask.
Rejected alternative: masking at each place an error is raised, which every new ``raise`` would
have to remember.
"""

from __future__ import annotations

import re

MASK = "***"

_USERINFO = re.compile(r"(?P<head>\b[a-z][a-z0-9+.-]*://[^/@:\s]*):(?P<secret>[^/@\s]+)@",
                       re.IGNORECASE)
_QUERY = re.compile(r"(?P<head>[?&;](?:api[_-]?key|apikey|key|token|access[_-]?token|"
                    r"password|passwd|pwd|secret|sig|signature|auth)=)(?P<secret>[^&#;\s\"']+)",
                    re.IGNORECASE)


def redacted(text: str) -> str:
    """``text`` with every URL password and secret query value replaced by ``***``."""
    text = _USERINFO.sub(lambda m: f"{m.group('head')}:{MASK}@", text)
    return _QUERY.sub(lambda m: f"{m.group('head')}{MASK}", text)
