"""Idle/Navi-aid state machine, wording, speech-queue policy and the SmartCane model (pure)."""
