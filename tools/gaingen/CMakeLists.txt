# gain-table generator
