"""The render engine: properties, the one drawing core and its adapters."""
