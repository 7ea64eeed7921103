# gains
