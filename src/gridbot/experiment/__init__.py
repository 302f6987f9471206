"""The paper's experiment: decision strategies, the closed loop, recordings and reports."""
