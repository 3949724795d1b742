links:
	- {length: 1}
