"""Global task planning: an instruction with ``@variables@`` becomes a short list of step sentences.

``base`` holds the request and backend interface, ``prompt`` and ``grammar`` build what the local
model sees, and ``local`` runs Gemma 3 270M through llama.cpp. Backends return sentences, never
calls; only the compiler turns sentences into skill calls.
"""
