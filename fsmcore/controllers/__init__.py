"""Engine-free controllers: free-flight motion and the transfer-phase impedance law."""
