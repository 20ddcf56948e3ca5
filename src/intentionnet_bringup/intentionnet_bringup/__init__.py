"""Orchestrator, command-line tool and run recording for the IntentionNet stack."""
