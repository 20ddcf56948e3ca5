"""DECISION and IntentionNet learned controllers: datasets, training, inference, node, replay."""
