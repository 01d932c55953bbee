"""Vision backends: image + prompt -> text, the role of the vision-language model."""
