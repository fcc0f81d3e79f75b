"""The TSM Kalman filter per obstacle, association and track lifecycle (pure)."""
