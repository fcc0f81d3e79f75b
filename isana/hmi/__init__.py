"""Human-machine interface at the edge: speech synthesis and speech recognition backends."""
