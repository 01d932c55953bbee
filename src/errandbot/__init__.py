"""errandbot: send a service robot on an errand in plain language, @variables@ filled on site."""

__version__ = "0.1.0"
