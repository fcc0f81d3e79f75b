"""The app's screens, one a module: main, field console, help, settings, map, transcript,
review and the typing prompt."""
