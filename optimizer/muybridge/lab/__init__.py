"""The Motion Lab (thesis ch. 7): the physics horse live, editable by hand, over a local
WebSocket service (`muybridge lab serve`, protocol in docs/lab-protocol.md)."""
