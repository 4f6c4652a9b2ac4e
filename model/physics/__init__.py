"""The physics: parameters, the symbolic equations, contact, road profiles, statics, energy."""
