"""One function that hides secrets in text meant for people: passwords in URLs, keys in queries.

``redacted("postgresql://bot:hunter2@db/errandbot")`` is ``"postgresql://bot:***@db/errandbot"``;
``?api_key=…``, ``&token=…`` and the like keep their name and lose their value. Decision: mask
where text leaves for a person (the command line's error line, ``config show``, the server's
error answers), so a new error message that names a URL cannot leak by forgetting to mask.
Rejected alternative: masking at each place an error is raised, which every new ``raise`` would
have to remember. Log records are text for people too: ``mask_logs`` masks every record made
in the process (errandbot's own and the web server's access log) before any handler sees it.
"""

from __future__ import annotations

import logging
import re
from typing import Any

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


class SecretFilter(logging.Filter):
    """A logging filter that masks, in place, the secrets in a record's message, its arguments
    and its traceback text (it lets every record through)."""

    def filter(self, record: logging.LogRecord) -> bool:
        """Mask ``record``; always True."""
        if isinstance(record.msg, str):
            record.msg = redacted(record.msg)
        if isinstance(record.args, tuple):
            record.args = tuple(_masked(a) for a in record.args)
        elif isinstance(record.args, dict):
            record.args = {k: _masked(v) for k, v in record.args.items()}
        if record.exc_info and not record.exc_text:
            record.exc_text = logging.Formatter().formatException(record.exc_info)
        if record.exc_text:
            record.exc_text = redacted(record.exc_text)
        if record.stack_info:
            record.stack_info = redacted(record.stack_info)
        return True


def _masked(value: Any) -> Any:
    """A log argument masked: text directly, anything else by its text if that holds a secret."""
    if isinstance(value, str):
        return redacted(value)
    if isinstance(value, int | float | bool) or value is None:
        return value
    text = str(value)
    masked = redacted(text)
    return value if masked == text else masked


def mask_logs() -> None:
    """From now on, mask every log record made in this process (``SecretFilter``, applied as
    the record is made, so that every handler, whoever attached it, gets it masked)."""
    make = logging.getLogRecordFactory()
    if getattr(make, "masks_secrets", False):
        return
    secret_filter = SecretFilter()

    def masked_record(*args: Any, **kwargs: Any) -> logging.LogRecord:
        record = make(*args, **kwargs)
        secret_filter.filter(record)
        return record

    masked_record.masks_secrets = True  # type: ignore[attr-defined]
    logging.setLogRecordFactory(masked_record)
