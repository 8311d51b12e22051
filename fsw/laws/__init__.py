"""Control laws: pure integer code with an init/step split. They know nothing of the wire."""
